#pragma once
// RTDE (UR "Real-Time Data Exchange", port 30004, protocol version 2) framing and payloads.
//
// A package is a big-endian uint16 total size (header included), a uint8 type (an ASCII letter),
// then the payload. Parsing is pure and bounded: it never reads past the bytes it is given, never
// allocates more than the frame it parses, and reports malformed input as an error value instead of
// throwing — so it can be fuzzed directly. Both directions are here because the fake controller in
// the tests speaks the server side.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace easel::robot::rtde {

enum class PackageType : std::uint8_t {
  request_protocol_version = 'V',
  get_urcontrol_version = 'v',
  text_message = 'M',
  data_package = 'U',
  setup_outputs = 'O',
  setup_inputs = 'I',
  start = 'S',
  pause = 'P',
};

inline constexpr std::size_t kHeaderSize = 3;
/// Larger frames are treated as garbage: a full output recipe of doubles is well below this.
inline constexpr std::size_t kMaxPackageSize = 4096;
inline constexpr std::uint16_t kProtocolVersion = 2;

struct Frame {
  PackageType type = PackageType::data_package;
  std::vector<std::uint8_t> payload;
};

enum class FrameStatus { complete, need_more, malformed };

struct FrameResult {
  FrameStatus status = FrameStatus::need_more;
  std::size_t consumed = 0;  ///< bytes of the input this frame used (0 unless complete)
  Frame frame;
  std::string error;  ///< why the input is malformed
};

/// Splits the next package off the front of a byte stream.
[[nodiscard]] FrameResult next_frame(std::span<const std::uint8_t> bytes);

[[nodiscard]] std::vector<std::uint8_t> encode_frame(PackageType type,
                                                     std::span<const std::uint8_t> payload);

// ----- field types of a recipe -----
enum class FieldType {
  boolean,
  uint8,
  uint32,
  uint64,
  int32,
  dbl,
  vector3d,
  vector6d,
  vector6int32,
  vector6uint32
};

[[nodiscard]] std::optional<FieldType> field_type_from_name(const std::string& name);
[[nodiscard]] std::string to_string(FieldType type);
[[nodiscard]] std::size_t wire_size(FieldType type);

/// One decoded value: numbers are widened to double (exact for every RTDE integer type up to 2^53).
using Value = std::vector<double>;

struct OutputRecipe {
  std::uint8_t id = 0;
  std::vector<std::string> names;
  std::vector<FieldType> types;
};

// ----- client → controller -----
[[nodiscard]] std::vector<std::uint8_t> encode_request_protocol_version(std::uint16_t version);
[[nodiscard]] std::vector<std::uint8_t> encode_get_urcontrol_version();
[[nodiscard]] std::vector<std::uint8_t> encode_setup_outputs(double frequency_hz,
                                                             const std::vector<std::string>& names);
/// 'I': the input fields this client will write (UR's rtde.py: the names, comma-separated). The
/// client then writes them with encode_data_package and the reply's recipe.
[[nodiscard]] std::vector<std::uint8_t> encode_setup_inputs(const std::vector<std::string>& names);
[[nodiscard]] std::vector<std::uint8_t> encode_start();
[[nodiscard]] std::vector<std::uint8_t> encode_pause();

// ----- controller → client (decoders return an error message on malformed payloads) -----
template <typename T>
struct Parsed {
  std::optional<T> value;
  std::string error;
  [[nodiscard]] bool ok() const { return value.has_value(); }
};

/// 'V', 'S' and 'P' replies: one uint8, non-zero = accepted.
[[nodiscard]] Parsed<bool> parse_accepted(const Frame& frame, PackageType expected);

struct ControllerVersion {
  std::uint32_t major = 0, minor = 0, bugfix = 0, build = 0;
};
[[nodiscard]] Parsed<ControllerVersion> parse_urcontrol_version(const Frame& frame);

/// 'O' reply: recipe id, then comma-separated type names; a name the controller does not know comes
/// back as NOT_FOUND, which is reported as an error naming the field.
[[nodiscard]] Parsed<OutputRecipe> parse_setup_outputs_reply(const Frame& frame,
                                                             const std::vector<std::string>& names);

/// 'I' reply: as 'O'; a field another client already writes comes back IN_USE, reported as an
/// error.
[[nodiscard]] Parsed<OutputRecipe> parse_setup_inputs_reply(const Frame& frame,
                                                            const std::vector<std::string>& names);

struct TextMessage {
  std::string message;
  std::string source;
  std::uint8_t level = 3;  ///< 0 exception, 1 error, 2 warning, 3 info
};
/// 'M' in protocol version 2: uint8 length + message, uint8 length + source, uint8 warning level.
[[nodiscard]] Parsed<TextMessage> parse_text_message(const Frame& frame);

/// 'U': recipe id, then the fields in recipe order. The size must match the recipe exactly. The
/// same layout carries a client's input data package (encode_data_package) to the controller.
[[nodiscard]] Parsed<std::vector<Value>> parse_data_package(const Frame& frame,
                                                            const OutputRecipe& recipe);

// ----- server side (used by the fake controller) -----
[[nodiscard]] std::vector<std::uint8_t> encode_accepted(PackageType type, bool accepted);
[[nodiscard]] std::vector<std::uint8_t> encode_urcontrol_version(const ControllerVersion& version);
/// `types` holds the type names to send back, including "NOT_FOUND" for unknown fields.
[[nodiscard]] std::vector<std::uint8_t> encode_setup_outputs_reply(
    std::uint8_t recipe_id, const std::vector<std::string>& types);
[[nodiscard]] std::vector<std::uint8_t> encode_setup_inputs_reply(
    std::uint8_t recipe_id, const std::vector<std::string>& types);
[[nodiscard]] std::vector<std::uint8_t> encode_text_message(const TextMessage& message);
[[nodiscard]] std::vector<std::uint8_t> encode_data_package(const OutputRecipe& recipe,
                                                            const std::vector<Value>& values);

/// Request payloads as the controller sees them.
[[nodiscard]] Parsed<std::uint16_t> parse_request_protocol_version(const Frame& frame);
struct OutputSetupRequest {
  double frequency_hz = 0.0;
  std::vector<std::string> names;
};
[[nodiscard]] Parsed<OutputSetupRequest> parse_setup_outputs_request(const Frame& frame);
[[nodiscard]] Parsed<std::vector<std::string>> parse_setup_inputs_request(const Frame& frame);

}  // namespace easel::robot::rtde
