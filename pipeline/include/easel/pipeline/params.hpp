#pragma once
// Strict reading of one stage's parameter section from params.json.
//
// Each stage reads its options struct field by field. A ParamReader remembers which keys were read
// and what value each field ended with (given or default), so the manifest can record the
// parameters with defaults filled in, and `finish()` rejects any key no field claimed (a misspelt
// parameter is an error, not a silent default).
//
//   ParamReader r(params, "disparity");
//   r.read("num_disparities", opts.num_disparities, [](int v) { return v > 0 && v % 16 == 0; },
//          "a positive multiple of 16");
//   r.finish();
//   manifest_section = r.resolved();

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <type_traits>
#include <utility>

#include "easel/core/json_fields.hpp"
#include "easel/core/json_reader.hpp"
#include "easel/pipeline/errors.hpp"

namespace easel::pipeline {

/// The bounds of a params.json text (an object of stage sections of parameters).
inline constexpr int kParamsMaxDepth = 16;

/// Reads params.json text: at most `max_bytes`, nested at most kParamsMaxDepth, no duplicate keys,
/// an object at the top. Throws ParamError("params", reason) otherwise. The one reader of params
/// for `easel run --params` and the server's `params` field.
[[nodiscard]] nlohmann::json parse_params(std::string_view text, std::size_t max_bytes);

class ParamReader {
 public:
  /// `section` is the stage's object from params.json (null when absent), `prefix` its name.
  ParamReader(const nlohmann::json& section, std::string prefix);

  template <typename T>
  void read(const std::string& key, T& value, const std::function<bool(const T&)>& valid = nullptr,
            const std::string& expectation = "") {
    if (section_.contains(key)) {
      const auto& v = section_.at(key);
      // The type and range are checked before converting: nlohmann casts a number to an integer
      // type unchecked, and 1e300 as int is undefined behaviour (found by fuzz/params_fuzz.cpp).
      if (!check_type(v, value)) {
        throw ParamError(prefix_ + "." + key, "has the wrong type (got " +
                                                  std::string(v.type_name()) + ", value " +
                                                  core::json_excerpt(v) + ")");
      }
      if (!in_range(v, value)) {
        throw ParamError(prefix_ + "." + key,
                         "is out of range (got " + core::json_excerpt(v) + ")");
      }
      try {
        value = v.get<T>();
      } catch (const nlohmann::json::exception&) {
        throw ParamError(prefix_ + "." + key, "has the wrong type (got " +
                                                  std::string(v.type_name()) + ", value " +
                                                  core::json_excerpt(v) + ")");
      }
      seen_.insert(key);
    }
    if (valid && !valid(value)) {
      throw ParamError(prefix_ + "." + key,
                       "must be " + (expectation.empty() ? std::string("valid") : expectation) +
                           " (got " + core::json_excerpt(nlohmann::json(value)) + ")");
    }
    resolved_[key] = value;
  }

  /// Throws ParamError for the first key that no read() claimed.
  void finish() const;

  [[nodiscard]] const nlohmann::json& resolved() const { return resolved_; }

 private:
  // nlohmann converts 2.7 to int silently and true to 1; parameters must say what they mean.
  template <typename T>
  static bool check_type(const nlohmann::json& v, const T&) {
    if constexpr (std::is_same_v<T, bool>) {
      return v.is_boolean();
    } else if constexpr (std::is_integral_v<T>) {
      return v.is_number_integer();
    } else if constexpr (std::is_floating_point_v<T>) {
      return v.is_number();
    } else if constexpr (std::is_same_v<T, std::string>) {
      return v.is_string();
    } else {
      return true;
    }
  }

  // An integer parameter must fit its type; the other types convert without loss of meaning.
  template <typename T>
  static bool in_range(const nlohmann::json& v, const T&) {
    if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
      return core::fitting_integer<T>(v).has_value();
    } else {
      return true;
    }
  }

  nlohmann::json section_;
  std::string prefix_;
  std::set<std::string> seen_;
  nlohmann::json resolved_ = nlohmann::json::object();
};

}  // namespace easel::pipeline
