// strokes.json as the paint stage reads it back (planning::strokes_from_json). Documented refusal:
// std::invalid_argument naming the field; anything else escaping is a finding.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string_view>

#include "easel/core/json_reader.hpp"
#include "easel/planning/strokes_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  nlohmann::json j;
  try {
    j = easel::core::read_json(text);  // as JobDirectory::read_json reads the artifact
  } catch (const easel::core::JsonError&) {
    return 0;
  }
  try {
    const auto parsed = easel::planning::strokes_from_json(j);
    for (const auto& stroke : parsed.schedule.strokes) {
      if (stroke.colour < 0 || static_cast<std::size_t>(stroke.colour) >= parsed.palette.size()) {
        __builtin_trap();  // the reader promised palette indices
      }
    }
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
