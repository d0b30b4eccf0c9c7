#include "easel/core/json_fields.hpp"

#include <algorithm>

#include "easel/core/json_reader.hpp"

namespace easel::core {
namespace {

std::string expected_list(std::initializer_list<std::string_view> allowed) {
  std::string out;
  std::size_t i = 0;
  for (const auto name : allowed) {
    if (i > 0) {
      out += i + 1 == allowed.size() ? " or " : ", ";
    }
    out += name;
    ++i;
  }
  return out;
}

// A key from the input, shortened: a 200 KB key must not come back whole in the message.
std::string quoted_key(std::string_view key) {
  constexpr std::size_t kMax = 40;
  if (key.size() <= kMax) {
    return "'" + std::string(key) + "'";
  }
  return "'" + std::string(key.substr(0, kMax - 3)) + "...'";
}

[[noreturn]] void not_an_object(const nlohmann::json& j, const std::string& where) {
  throw std::invalid_argument(where + ": expected an object (got " + json_excerpt(j) + ")");
}

}  // namespace

void require_only_fields(const nlohmann::json& j, std::initializer_list<std::string_view> allowed,
                         const std::string& where) {
  if (!j.is_object()) {
    not_an_object(j, where);
  }
  for (const auto& item : j.items()) {
    if (std::find(allowed.begin(), allowed.end(), item.key()) == allowed.end()) {
      throw std::invalid_argument(where + ": unknown field " + quoted_key(item.key()) +
                                  " (expected " + expected_list(allowed) + ")");
    }
  }
}

const nlohmann::json& required_field(const nlohmann::json& j, std::string_view key,
                                     const std::string& where) {
  if (!j.is_object()) {
    not_an_object(j, where);
  }
  const auto it = j.find(key);
  if (it == j.end()) {
    throw std::invalid_argument(where + ": missing field " + quoted_key(key));
  }
  return *it;
}

namespace detail {

void bad_field(const std::string& where, std::string_view key, const std::string& what,
               const nlohmann::json& value) {
  throw std::invalid_argument(where + ": field " + quoted_key(key) + " " + what + " (got " +
                              json_excerpt(value) + ")");
}

}  // namespace detail

}  // namespace easel::core
