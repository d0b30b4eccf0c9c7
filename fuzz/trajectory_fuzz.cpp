// trajectory.json (planning::Trajectory from_json). Documented refusal: std::invalid_argument
// naming the field; anything else escaping is a finding. An accepted trajectory must write and read
// back to the same value.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string_view>

#include "easel/core/json_reader.hpp"
#include "easel/planning/trajectory.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  nlohmann::json j;
  try {
    j = easel::core::read_json(text);  // as JobDirectory::read_json reads the artifact
  } catch (const easel::core::JsonError&) {
    return 0;
  }
  easel::planning::Trajectory t;
  try {
    t = j.get<easel::planning::Trajectory>();
  } catch (const std::invalid_argument&) {
    return 0;
  }
  const nlohmann::json written = t;
  if (written.get<easel::planning::Trajectory>() != t) __builtin_trap();
  return 0;
}
