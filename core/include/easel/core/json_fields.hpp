#pragma once
// Typed fields of untrusted JSON objects (a value read_json returned): the one place that refuses
// unknown keys, missing fields, wrong types and integers out of range. Every message starts with
// where the value sits, as the caller names it ("strokes[3]: field 'colour' must be an integer in
// [0, 255]"), and quotes no value whole (json_excerpt), so a deep value cannot overflow the stack
// of the code that reports it.
//
//   core::require_only_fields(j, {"x", "y", "kind"}, where);
//   const int x = core::field<int>(j, "x", where);

#include <concepts>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace easel::core {

/// `j` is an object whose keys are all in `allowed`. Throws std::invalid_argument "<where>:
/// expected an object (got …)" or "<where>: unknown field 'k' (expected a, b or c)".
void require_only_fields(const nlohmann::json& j, std::initializer_list<std::string_view> allowed,
                         const std::string& where);

/// j[key]. Throws std::invalid_argument "<where>: missing field 'key'" (and "expected an object"
/// when `j` is none).
[[nodiscard]] const nlohmann::json& required_field(const nlohmann::json& j, std::string_view key,
                                                   const std::string& where);

/// `v` as T when it is a JSON integer (not a float, not bool) within T's range; nullopt otherwise.
/// nlohmann's get<int>() converts any number with a plain cast: 2.5 becomes 2, 2^32 wraps to 0 and
/// 1e300 is undefined behaviour (found by the fuzzers). Every integer read from outside uses this.
template <std::integral T>
[[nodiscard]] std::optional<T> fitting_integer(const nlohmann::json& v) {
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (std::in_range<T>(u)) return static_cast<T>(u);
  } else if (v.is_number_integer()) {
    const auto i = v.get<std::int64_t>();
    if (std::in_range<T>(i)) return static_cast<T>(i);
  }
  return std::nullopt;
}

namespace detail {
[[noreturn]] void bad_field(const std::string& where, std::string_view key, const std::string& what,
                            const nlohmann::json& value);
}  // namespace detail

/// j[key] as T. Integers (not bool) must be JSON integers within T's range — nlohmann converts any
/// number unchecked, and 1e300 as int is undefined behaviour; floating point takes any number;
/// bool and std::string take their own JSON type; anything else goes through nlohmann's conversion,
/// whose failure is reported as a wrong type. Throws std::invalid_argument naming the field.
template <typename T>
[[nodiscard]] T field(const nlohmann::json& j, std::string_view key, const std::string& where) {
  const nlohmann::json& v = required_field(j, key, where);
  if constexpr (std::same_as<T, bool>) {
    if (!v.is_boolean()) detail::bad_field(where, key, "must be true or false", v);
    return v.get<bool>();
  } else if constexpr (std::integral<T>) {
    const auto value = fitting_integer<T>(v);
    if (!value) {
      detail::bad_field(where, key,
                        "must be an integer in [" + std::to_string(std::numeric_limits<T>::min()) +
                            ", " + std::to_string(std::numeric_limits<T>::max()) + "]",
                        v);
    }
    return *value;
  } else if constexpr (std::floating_point<T>) {
    if (!v.is_number()) detail::bad_field(where, key, "must be a number", v);
    return v.get<T>();
  } else if constexpr (std::same_as<T, std::string>) {
    if (!v.is_string()) detail::bad_field(where, key, "must be a string", v);
    return v.get<std::string>();
  } else {
    try {
      return v.get<T>();
    } catch (const nlohmann::json::exception&) {
      detail::bad_field(where, key, "has the wrong type", v);
    }
  }
}

}  // namespace easel::core
