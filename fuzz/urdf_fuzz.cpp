// URDF text → RobotModel (urdfdom, then our checks). Mesh files are resolved (existence only) but
// never loaded: a fuzzer must not make assimp open whatever path the input names. Meshes are
// covered by the robot model's unit tests with project-made files.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "easel/sim/robot_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  easel::sim::RobotLoadOptions options;
  options.load_visual_meshes = false;
  options.load_collision_meshes = false;
  options.search.match_path_suffixes = false;
  try {
    const auto model = easel::sim::parse_robot_model(text, "urdf-fuzz-no-such-dir", options);
    // Indices the model hands out must be valid: simulators index with them unchecked.
    for (const auto& joint : model.joints) {
      if (joint.parent_link < 0 || joint.child_link < 0 ||
          static_cast<std::size_t>(joint.parent_link) >= model.links.size() ||
          static_cast<std::size_t>(joint.child_link) >= model.links.size()) {
        __builtin_trap();
      }
    }
    if (model.root_link < 0 || static_cast<std::size_t>(model.root_link) >= model.links.size()) {
      __builtin_trap();
    }
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
