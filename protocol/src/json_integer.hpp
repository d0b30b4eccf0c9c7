#pragma once
// Integer fields of the wire types. nlohmann's get<int>() accepts any number and converts it with
// a plain cast, so 2.5 silently becomes 2 and 1e300 is undefined behaviour (found by
// fuzz/protocol_fuzz.cpp). The protocol's integers must be JSON integers that fit their type.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "easel/core/json_fields.hpp"
#include "easel/core/json_reader.hpp"

namespace easel::protocol::detail {

/// Throws nlohmann::json::type_error when j[key] is not an integer and json::out_of_range when it
/// does not fit T (or j has no `key`), as the from_json contract of the wire types says.
template <typename T>
T integer_field(const nlohmann::json& j, const char* key) {
  const nlohmann::json& v = j.at(key);
  if (!v.is_number_integer()) {
    throw nlohmann::json::type_error::create(
        302, std::string("field '") + key + "' must be an integer, not " + v.type_name(), &v);
  }
  const auto value = core::fitting_integer<T>(v);
  if (!value) {
    throw nlohmann::json::out_of_range::create(
        406, std::string("field '") + key + "' is out of range: " + core::json_excerpt(v), &v);
  }
  return *value;
}

}  // namespace easel::protocol::detail
