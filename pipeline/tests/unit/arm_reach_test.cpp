// A simulated studio the arm cannot reach is refused when the arm is made: before any job runs its
// perception, in one line that names what is out of reach.

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "easel/pipeline/arm.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::pipeline {
namespace {

// The checked-in studio, copied so its scene can be edited (its paths are relative to it).
std::filesystem::path studio_with(const testing::ScratchDir& tmp,
                                  const std::function<void(nlohmann::json&)>& edit) {
  const auto dir = tmp / "studio";
  std::filesystem::copy(testing::source_dir() / "assets/studio", dir,
                        std::filesystem::copy_options::recursive);
  nlohmann::json scene;
  std::ifstream(dir / "scene.json") >> scene;
  edit(scene);
  std::ofstream(dir / "scene.json") << scene.dump(2);
  return dir / "scene.json";
}

std::string refusal(const std::filesystem::path& scene) {
  try {
    (void)make_arm("sim:" + scene.string());
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(ArmReach, TheCheckedInStudioIsInReach) {
  const testing::ScratchDir tmp;
  EXPECT_EQ(refusal(studio_with(tmp, [](nlohmann::json&) {})), "(accepted)");
}

TEST(ArmReach, ACanvasOutOfReachIsRefusedWhenTheArmIsMade) {
  const testing::ScratchDir tmp;
  const auto scene = studio_with(tmp, [](nlohmann::json& s) {
    s["canvas"]["pose"]["xyz_m"][0] = s["canvas"]["pose"]["xyz_m"][0].get<double>() + 2.0;
  });
  const std::string e = refusal(scene);
  EXPECT_NE(e.find("the arm cannot reach its studio: canvas corners top-left, top-right, "
                   "bottom-right, bottom-left"),
            std::string::npos)
      << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << "one line";
  EXPECT_LT(e.size(), 300U);
}

TEST(ArmReach, APotOutOfReachIsNamed) {
  const testing::ScratchDir tmp;
  const auto scene =
      studio_with(tmp, [](nlohmann::json& s) { s["paint_pots"][2]["position_m"][0] = 3.0; });
  const std::string e = refusal(scene);
  EXPECT_NE(e.find("the arm cannot reach its studio: the pot of colour 2"), std::string::npos) << e;
}

}  // namespace
}  // namespace easel::pipeline
