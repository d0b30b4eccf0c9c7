// The studio scene file (sim::parse_scene). Paths in it are only resolved against a base folder,
// never opened, so no scratch files are needed. Documented refusal: std::invalid_argument.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "easel/sim/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto scene = easel::sim::parse_scene(text, "studio");
    (void)scene.pot_for(scene.paint_pots.front().colour);  // parse promises a non-empty pot list
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
