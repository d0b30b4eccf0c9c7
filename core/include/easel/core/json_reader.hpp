#pragma once
// The one reader of untrusted JSON text: bounded in size and nesting, strict about duplicate keys.
//
//   const nlohmann::json params = easel::core::read_json(text, {.max_bytes = 256 * 1024});
//   ...  // throws easel::core::JsonError("nested deeper than 32 levels at byte 412")
//
// nlohmann-json parses iteratively, but printing (dump) and comparing values recurse once per
// level: a value nested 100,000 deep parses fine and then overflows the stack of whoever prints it
// in an error message. Every parser of external input goes through read_json, and error messages
// quote values with json_excerpt, which never recurses.

#include <cstddef>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>

namespace easel::core {

struct JsonLimits {
  /// The largest text accepted, in bytes.
  std::size_t max_bytes = 16 * 1024 * 1024;
  /// The deepest nesting of objects and arrays accepted (a bare scalar is depth 0, `[1]` depth 1).
  int max_depth = 32;
};

/// Refused JSON text: the message says why and where (a byte offset where the parser knows one).
class JsonError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses `text` as one JSON value within `limits`. Refused (JsonError): text over max_bytes,
/// invalid JSON, nesting deeper than max_depth, an object with the same key twice, a number beyond
/// the range of a double. Throws std::invalid_argument when `limits` are not positive.
[[nodiscard]] nlohmann::json read_json(std::string_view text, const JsonLimits& limits = {});

/// At most `max_chars` characters that show a value in an error message without printing it
/// whole: scalars as JSON (long strings cut with "..."), containers by kind and size
/// ("an object of 3 keys", "an array of 120000 values"). Never recurses.
[[nodiscard]] std::string json_excerpt(const nlohmann::json& value, std::size_t max_chars = 60);

}  // namespace easel::core
