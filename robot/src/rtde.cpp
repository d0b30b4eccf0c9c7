#include "easel/robot/rtde.hpp"

#include <bit>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace easel::robot::rtde {
namespace {

constexpr std::array<std::pair<FieldType, const char*>, 10> kTypeNames{{
    {FieldType::boolean, "BOOL"},
    {FieldType::uint8, "UINT8"},
    {FieldType::uint32, "UINT32"},
    {FieldType::uint64, "UINT64"},
    {FieldType::int32, "INT32"},
    {FieldType::dbl, "DOUBLE"},
    {FieldType::vector3d, "VECTOR3D"},
    {FieldType::vector6d, "VECTOR6D"},
    {FieldType::vector6int32, "VECTOR6INT32"},
    {FieldType::vector6uint32, "VECTOR6UINT32"},
}};

bool known_type(std::uint8_t t) {
  switch (static_cast<PackageType>(t)) {
    case PackageType::request_protocol_version:
    case PackageType::get_urcontrol_version:
    case PackageType::text_message:
    case PackageType::data_package:
    case PackageType::setup_outputs:
    case PackageType::setup_inputs:
    case PackageType::start:
    case PackageType::pause:
      return true;
  }
  return false;
}

std::string type_letter(PackageType t) {
  const auto c = static_cast<unsigned char>(t);
  if (c >= 0x20 && c < 0x7f) return std::string("'") + static_cast<char>(c) + "'";
  return "0x" + std::to_string(c);
}

// Big-endian reader over a bounded span; every read checks the remaining length first.
class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  [[nodiscard]] std::size_t remaining() const { return bytes_.size() - pos_; }
  bool u8(std::uint8_t& v) {
    if (remaining() < 1) return false;
    v = bytes_[pos_++];
    return true;
  }
  bool u16(std::uint16_t& v) {
    std::uint64_t x = 0;
    if (!big(2, x)) return false;
    v = static_cast<std::uint16_t>(x);
    return true;
  }
  bool u32(std::uint32_t& v) {
    std::uint64_t x = 0;
    if (!big(4, x)) return false;
    v = static_cast<std::uint32_t>(x);
    return true;
  }
  bool u64(std::uint64_t& v) { return big(8, v); }
  bool f64(double& v) {
    std::uint64_t x = 0;
    if (!big(8, x)) return false;
    v = std::bit_cast<double>(x);
    return true;
  }
  bool bytes(std::size_t n, std::string& out) {
    if (remaining() < n) return false;
    out.assign(reinterpret_cast<const char*>(bytes_.data() + pos_), n);
    pos_ += n;
    return true;
  }
  std::string rest() {
    std::string out;
    bytes(remaining(), out);
    return out;
  }

 private:
  bool big(std::size_t n, std::uint64_t& v) {
    if (remaining() < n) return false;
    v = 0;
    for (std::size_t i = 0; i < n; ++i)
      v = (v << 8) | bytes_[pos_ + i];
    pos_ += n;
    return true;
  }
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
};

class Writer {
 public:
  void u8(std::uint8_t v) { out.push_back(v); }
  void u16(std::uint16_t v) { big(v, 2); }
  void u32(std::uint32_t v) { big(v, 4); }
  void u64(std::uint64_t v) { big(v, 8); }
  void f64(double v) { big(std::bit_cast<std::uint64_t>(v), 8); }
  void text(const std::string& s) { out.insert(out.end(), s.begin(), s.end()); }
  std::vector<std::uint8_t> out;

 private:
  void big(std::uint64_t v, int n) {
    for (int i = n - 1; i >= 0; --i)
      out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
};

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> parts;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, ','))
    parts.push_back(item);
  if (!s.empty() && s.back() == ',') parts.emplace_back();
  return parts;
}

std::string join_commas(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) s.push_back(',');
    s.append(names[i]);
  }
  return s;
}

template <typename T>
Parsed<T> fail(std::string message) {
  return Parsed<T>{std::nullopt, std::move(message)};
}

bool type_is(const Frame& f, PackageType expected, std::string& error) {
  if (f.type == expected) return true;
  error = "expected an RTDE " + type_letter(expected) + " package, got " + type_letter(f.type);
  return false;
}

}  // namespace

FrameResult next_frame(std::span<const std::uint8_t> bytes) {
  FrameResult r;
  if (bytes.size() < kHeaderSize) return r;
  const std::size_t size = (static_cast<std::size_t>(bytes[0]) << 8) | bytes[1];
  const std::uint8_t type = bytes[2];
  if (size < kHeaderSize) {
    r.status = FrameStatus::malformed;
    r.error = "RTDE package size " + std::to_string(size) + " is smaller than its 3-byte header";
    return r;
  }
  if (size > kMaxPackageSize) {
    r.status = FrameStatus::malformed;
    r.error = "RTDE package size " + std::to_string(size) + " exceeds the limit of " +
              std::to_string(kMaxPackageSize) + " bytes";
    return r;
  }
  if (!known_type(type)) {
    r.status = FrameStatus::malformed;
    r.error = "unknown RTDE package type " + type_letter(static_cast<PackageType>(type));
    return r;
  }
  if (bytes.size() < size) return r;
  r.status = FrameStatus::complete;
  r.consumed = size;
  r.frame.type = static_cast<PackageType>(type);
  r.frame.payload.assign(bytes.begin() + kHeaderSize,
                         bytes.begin() + static_cast<std::ptrdiff_t>(size));
  return r;
}

std::vector<std::uint8_t> encode_frame(PackageType type, std::span<const std::uint8_t> payload) {
  if (payload.size() + kHeaderSize > kMaxPackageSize) {
    throw std::invalid_argument("RTDE payload of " + std::to_string(payload.size()) +
                                " bytes exceeds the package size limit");
  }
  Writer w;
  w.u16(static_cast<std::uint16_t>(payload.size() + kHeaderSize));
  w.u8(static_cast<std::uint8_t>(type));
  w.out.insert(w.out.end(), payload.begin(), payload.end());
  return w.out;
}

std::optional<FieldType> field_type_from_name(const std::string& name) {
  for (const auto& [t, n] : kTypeNames) {
    if (name == n) return t;
  }
  return std::nullopt;
}

std::string to_string(FieldType type) {
  for (const auto& [t, n] : kTypeNames) {
    if (t == type) return n;
  }
  return "UNKNOWN";
}

std::size_t wire_size(FieldType type) {
  switch (type) {
    case FieldType::boolean:
    case FieldType::uint8:
      return 1;
    case FieldType::uint32:
    case FieldType::int32:
      return 4;
    case FieldType::uint64:
    case FieldType::dbl:
      return 8;
    case FieldType::vector3d:
      return 24;
    case FieldType::vector6d:
      return 48;
    case FieldType::vector6int32:
    case FieldType::vector6uint32:
      return 24;
  }
  return 0;
}

std::vector<std::uint8_t> encode_request_protocol_version(std::uint16_t version) {
  Writer w;
  w.u16(version);
  return encode_frame(PackageType::request_protocol_version, w.out);
}

std::vector<std::uint8_t> encode_get_urcontrol_version() {
  return encode_frame(PackageType::get_urcontrol_version, {});
}

std::vector<std::uint8_t> encode_setup_outputs(double frequency_hz,
                                               const std::vector<std::string>& names) {
  Writer w;
  w.f64(frequency_hz);
  w.text(join_commas(names));
  return encode_frame(PackageType::setup_outputs, w.out);
}

std::vector<std::uint8_t> encode_setup_inputs(const std::vector<std::string>& names) {
  Writer w;
  w.text(join_commas(names));
  return encode_frame(PackageType::setup_inputs, w.out);
}

std::vector<std::uint8_t> encode_start() {
  return encode_frame(PackageType::start, {});
}
std::vector<std::uint8_t> encode_pause() {
  return encode_frame(PackageType::pause, {});
}

Parsed<bool> parse_accepted(const Frame& frame, PackageType expected) {
  std::string error;
  if (!type_is(frame, expected, error)) return fail<bool>(error);
  if (frame.payload.size() != 1) {
    return fail<bool>("RTDE " + type_letter(expected) + " reply has " +
                      std::to_string(frame.payload.size()) + " payload bytes, expected 1");
  }
  return {frame.payload[0] != 0, {}};
}

Parsed<ControllerVersion> parse_urcontrol_version(const Frame& frame) {
  std::string error;
  if (!type_is(frame, PackageType::get_urcontrol_version, error))
    return fail<ControllerVersion>(error);
  if (frame.payload.size() != 16) {
    return fail<ControllerVersion>("RTDE 'v' reply has " + std::to_string(frame.payload.size()) +
                                   " payload bytes, expected 16");
  }
  Reader r(frame.payload);
  ControllerVersion v;
  r.u32(v.major);
  r.u32(v.minor);
  r.u32(v.bugfix);
  r.u32(v.build);
  return {v, {}};
}

namespace {

// 'O' and 'I' replies: recipe id, then the comma-separated types of the requested fields.
Parsed<OutputRecipe> parse_setup_reply(const Frame& frame, const std::vector<std::string>& names,
                                       PackageType type, const std::string& direction) {
  std::string error;
  if (!type_is(frame, type, error)) return fail<OutputRecipe>(error);
  const std::string letter = type_letter(type);
  Reader r(frame.payload);
  OutputRecipe recipe;
  if (!r.u8(recipe.id)) return fail<OutputRecipe>("RTDE " + letter + " reply is empty");
  const auto types = split_commas(r.rest());
  if (types.size() != names.size()) {
    return fail<OutputRecipe>("RTDE " + letter + " reply lists " + std::to_string(types.size()) +
                              " types for " + std::to_string(names.size()) + " requested fields");
  }
  for (std::size_t i = 0; i < types.size(); ++i) {
    if (types[i] == "NOT_FOUND") {
      return fail<OutputRecipe>("the controller does not know the RTDE " + direction + " field '" +
                                names[i] + "'");
    }
    if (types[i] == "IN_USE") {
      return fail<OutputRecipe>("another RTDE client already writes the input field '" + names[i] +
                                "'");
    }
    const auto t = field_type_from_name(types[i]);
    if (!t) {
      return fail<OutputRecipe>("RTDE " + letter + " reply gives unknown type '" + types[i] +
                                "' for field '" + names[i] + "'");
    }
    recipe.types.push_back(*t);
  }
  if (recipe.id == 0) {
    return fail<OutputRecipe>("the controller refused the RTDE " + direction + " recipe (id 0)");
  }
  recipe.names = names;
  return {recipe, {}};
}

}  // namespace

Parsed<OutputRecipe> parse_setup_outputs_reply(const Frame& frame,
                                               const std::vector<std::string>& names) {
  return parse_setup_reply(frame, names, PackageType::setup_outputs, "output");
}

Parsed<OutputRecipe> parse_setup_inputs_reply(const Frame& frame,
                                              const std::vector<std::string>& names) {
  return parse_setup_reply(frame, names, PackageType::setup_inputs, "input");
}

Parsed<TextMessage> parse_text_message(const Frame& frame) {
  std::string error;
  if (!type_is(frame, PackageType::text_message, error)) return fail<TextMessage>(error);
  Reader r(frame.payload);
  TextMessage m;
  std::uint8_t n = 0;
  if (!r.u8(n) || !r.bytes(n, m.message))
    return fail<TextMessage>("RTDE 'M' message text truncated");
  if (!r.u8(n) || !r.bytes(n, m.source)) return fail<TextMessage>("RTDE 'M' source truncated");
  if (!r.u8(m.level)) return fail<TextMessage>("RTDE 'M' warning level missing");
  if (r.remaining() != 0) return fail<TextMessage>("RTDE 'M' package has trailing bytes");
  return {m, {}};
}

Parsed<std::vector<Value>> parse_data_package(const Frame& frame, const OutputRecipe& recipe) {
  std::string error;
  if (!type_is(frame, PackageType::data_package, error)) return fail<std::vector<Value>>(error);
  Reader r(frame.payload);
  std::uint8_t id = 0;
  if (!r.u8(id)) return fail<std::vector<Value>>("RTDE data package is empty");
  if (id != recipe.id) {
    return fail<std::vector<Value>>("RTDE data package for recipe " + std::to_string(id) +
                                    ", expected recipe " + std::to_string(recipe.id));
  }
  std::size_t expected = 0;
  for (FieldType t : recipe.types)
    expected += wire_size(t);
  if (r.remaining() != expected) {
    return fail<std::vector<Value>>("RTDE data package has " + std::to_string(r.remaining()) +
                                    " data bytes, the recipe needs " + std::to_string(expected));
  }
  std::vector<Value> values;
  values.reserve(recipe.types.size());
  for (FieldType t : recipe.types) {
    Value v;
    std::uint8_t b = 0;
    std::uint32_t u32 = 0;
    std::uint64_t u64 = 0;
    double d = 0.0;
    switch (t) {
      case FieldType::boolean:
      case FieldType::uint8:
        r.u8(b);
        v.push_back(b);
        break;
      case FieldType::uint32:
        r.u32(u32);
        v.push_back(u32);
        break;
      case FieldType::int32:
        r.u32(u32);
        v.push_back(static_cast<std::int32_t>(u32));
        break;
      case FieldType::uint64:
        r.u64(u64);
        v.push_back(static_cast<double>(u64));
        break;
      case FieldType::dbl:
        r.f64(d);
        v.push_back(d);
        break;
      case FieldType::vector3d:
      case FieldType::vector6d:
        for (int i = 0; i < (t == FieldType::vector3d ? 3 : 6); ++i) {
          r.f64(d);
          v.push_back(d);
        }
        break;
      case FieldType::vector6int32:
      case FieldType::vector6uint32:
        for (int i = 0; i < 6; ++i) {
          r.u32(u32);
          v.push_back(t == FieldType::vector6int32
                          ? static_cast<double>(static_cast<std::int32_t>(u32))
                          : static_cast<double>(u32));
        }
        break;
    }
    values.push_back(std::move(v));
  }
  return {values, {}};
}

std::vector<std::uint8_t> encode_accepted(PackageType type, bool accepted) {
  const std::uint8_t b = accepted ? 1 : 0;
  return encode_frame(type, std::span<const std::uint8_t>(&b, 1));
}

std::vector<std::uint8_t> encode_urcontrol_version(const ControllerVersion& v) {
  Writer w;
  w.u32(v.major);
  w.u32(v.minor);
  w.u32(v.bugfix);
  w.u32(v.build);
  return encode_frame(PackageType::get_urcontrol_version, w.out);
}

std::vector<std::uint8_t> encode_setup_outputs_reply(std::uint8_t recipe_id,
                                                     const std::vector<std::string>& types) {
  Writer w;
  w.u8(recipe_id);
  w.text(join_commas(types));
  return encode_frame(PackageType::setup_outputs, w.out);
}

std::vector<std::uint8_t> encode_setup_inputs_reply(std::uint8_t recipe_id,
                                                    const std::vector<std::string>& types) {
  Writer w;
  w.u8(recipe_id);
  w.text(join_commas(types));
  return encode_frame(PackageType::setup_inputs, w.out);
}

std::vector<std::uint8_t> encode_text_message(const TextMessage& m) {
  if (m.message.size() > 255 || m.source.size() > 255) {
    throw std::invalid_argument("RTDE text message: message and source are limited to 255 bytes");
  }
  Writer w;
  w.u8(static_cast<std::uint8_t>(m.message.size()));
  w.text(m.message);
  w.u8(static_cast<std::uint8_t>(m.source.size()));
  w.text(m.source);
  w.u8(m.level);
  return encode_frame(PackageType::text_message, w.out);
}

std::vector<std::uint8_t> encode_data_package(const OutputRecipe& recipe,
                                              const std::vector<Value>& values) {
  if (values.size() != recipe.types.size()) {
    throw std::invalid_argument("RTDE data package: " + std::to_string(values.size()) +
                                " values for a recipe of " + std::to_string(recipe.types.size()));
  }
  Writer w;
  w.u8(recipe.id);
  for (std::size_t i = 0; i < values.size(); ++i) {
    const FieldType t = recipe.types[i];
    const std::size_t n = t == FieldType::vector3d ? 3
                          : (t == FieldType::vector6d || t == FieldType::vector6int32 ||
                             t == FieldType::vector6uint32)
                              ? 6
                              : 1;
    if (values[i].size() != n) {
      throw std::invalid_argument("RTDE data package: field '" + recipe.names[i] + "' needs " +
                                  std::to_string(n) + " values");
    }
    for (double x : values[i]) {
      switch (t) {
        case FieldType::boolean:
        case FieldType::uint8:
          w.u8(static_cast<std::uint8_t>(x));
          break;
        case FieldType::uint32:
        case FieldType::vector6uint32:
          w.u32(static_cast<std::uint32_t>(x));
          break;
        case FieldType::int32:
        case FieldType::vector6int32:
          w.u32(static_cast<std::uint32_t>(static_cast<std::int32_t>(x)));
          break;
        case FieldType::uint64:
          w.u64(static_cast<std::uint64_t>(x));
          break;
        case FieldType::dbl:
        case FieldType::vector3d:
        case FieldType::vector6d:
          w.f64(x);
          break;
      }
    }
  }
  return encode_frame(PackageType::data_package, w.out);
}

Parsed<std::uint16_t> parse_request_protocol_version(const Frame& frame) {
  std::string error;
  if (!type_is(frame, PackageType::request_protocol_version, error))
    return fail<std::uint16_t>(error);
  Reader r(frame.payload);
  std::uint16_t v = 0;
  if (frame.payload.size() != 2 || !r.u16(v))
    return fail<std::uint16_t>("RTDE 'V' request needs 2 bytes");
  return {v, {}};
}

Parsed<OutputSetupRequest> parse_setup_outputs_request(const Frame& frame) {
  std::string error;
  if (!type_is(frame, PackageType::setup_outputs, error)) return fail<OutputSetupRequest>(error);
  Reader r(frame.payload);
  OutputSetupRequest req;
  if (!r.f64(req.frequency_hz))
    return fail<OutputSetupRequest>("RTDE 'O' request lacks the frequency");
  req.names = split_commas(r.rest());
  return {req, {}};
}

Parsed<std::vector<std::string>> parse_setup_inputs_request(const Frame& frame) {
  std::string error;
  if (!type_is(frame, PackageType::setup_inputs, error)) {
    return fail<std::vector<std::string>>(error);
  }
  Reader r(frame.payload);
  return {split_commas(r.rest()), {}};
}

}  // namespace easel::robot::rtde
