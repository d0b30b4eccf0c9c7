// The project's own studio under assets/studio: the arm loads, its chain is 6-DOF, and the scene
// file parses strictly.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "easel/sim/arm.hpp"
#include "easel/sim/kinematics.hpp"
#include "easel/sim/robot_model.hpp"
#include "easel/sim/scene.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::sim {
namespace {

namespace fs = std::filesystem;

fs::path studio_dir() {
  return testing::source_dir() / "assets" / "studio";
}

std::string scene_text() {
  std::ifstream in(studio_dir() / "scene.json");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string error_of_edit(const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json j = nlohmann::json::parse(scene_text());
  edit(j);
  try {
    (void)parse_scene(j.dump(), studio_dir());
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(StudioAssets, DefaultArmIsASixDofChainWithBrush) {
  const Scene scene = load_scene(studio_dir() / "scene.json");
  const RobotModel arm = load_robot_model(scene.arm.urdf);
  const KinematicChain chain(arm, scene.arm.base_link, scene.arm.tool_link);
  ASSERT_EQ(chain.dof(), 6);
  for (const auto& j : chain.joints()) {
    EXPECT_EQ(j.type, JointType::revolute) << j.name;
    EXPECT_LT(j.limits.lower, 0.0) << j.name;
    EXPECT_GT(j.limits.upper, 0.0) << j.name;
    EXPECT_GT(j.limits.effort, 0.0) << j.name;
  }
  for (const Link& link : arm.links) {
    for (const Geometry& g : link.visuals) {
      if (const auto* m = std::get_if<MeshShape>(&g.shape)) {
        EXPECT_FALSE(m->mesh.triangles.empty()) << link.name;
      }
    }
  }
  EXPECT_NO_THROW((void)arm.link_index("brush_bristles"));
  ASSERT_EQ(scene.arm.home_joints_rad.size(), 6u);

  // At home the brush hangs over the canvas pointing down into it.
  const Eigen::VectorXd home =
      Eigen::Map<const Eigen::VectorXd>(scene.arm.home_joints_rad.data(), 6);
  const Eigen::Isometry3d tip = scene.arm.base_pose * chain.forward(home);
  EXPECT_LT(tip.linear().col(2).dot(scene.canvas.outward_normal()), -0.99);
  const planning::ToolPoint above = scene.canvas.to_canvas(tip.translation());
  EXPECT_GT(above.z_mm, 50.0);
  EXPECT_GT(above.x_mm, 0.0);
  EXPECT_LT(above.x_mm, scene.canvas.width_mm);
  EXPECT_GT(above.y_mm, 0.0);
  EXPECT_LT(above.y_mm, scene.canvas.height_mm);
}

TEST(StudioAssets, SceneHasAPotPerPaletteColourAndACup) {
  const Scene scene = load_scene(studio_dir() / "scene.json");
  EXPECT_EQ(scene.paint_pots.size(), 6u);
  EXPECT_EQ(scene.pot_for(3).colour, 3);
  EXPECT_THROW((void)scene.pot_for(9), std::invalid_argument);
  EXPECT_TRUE(fs::exists(scene.water_cup.mesh));
  EXPECT_GT(scene.water_cup.depth_mm, 0.0);
}

TEST(Scene, CanvasFrameRoundTripsAndZIsHeight) {
  const Scene scene = load_scene(studio_dir() / "scene.json");
  const planning::ToolPoint p{120.0, 80.0, 15.0};
  const planning::ToolPoint back = scene.canvas.to_canvas(scene.canvas.to_world(p));
  EXPECT_NEAR(back.x_mm, p.x_mm, 1e-9);
  EXPECT_NEAR(back.y_mm, p.y_mm, 1e-9);
  EXPECT_NEAR(back.z_mm, p.z_mm, 1e-9);
  const Eigen::Vector3d surface = scene.canvas.to_world({120.0, 80.0, 0.0});
  EXPECT_NEAR((scene.canvas.to_world(p) - surface).dot(scene.canvas.outward_normal()), 0.015,
              1e-12);
}

TEST(Scene, StrictParsingNamesTheField) {
  EXPECT_NE(error_of_edit([](auto& j) { j["canvas"]["colour"] = 1; })
                .find("scene.canvas: unknown field 'colour' (expected pose, width_mm, height_mm or "
                      "thickness_mm)"),
            std::string::npos);
  EXPECT_NE(error_of_edit([](auto& j) { j["canvas"].erase("width_mm"); }).find("width_mm"),
            std::string::npos);
  EXPECT_NE(
      error_of_edit([](auto& j) { j["canvas"]["height_mm"] = -3; }).find("scene.canvas.height_mm"),
      std::string::npos);
  EXPECT_NE(error_of_edit([](auto& j) { j["arm"]["urdf"] = 5; }).find("scene.arm.urdf"),
            std::string::npos);
  EXPECT_NE(error_of_edit([](auto& j) {
              j["paint_pots"][1]["colour"] = 0;
            }).find("scene.paint_pots[1].colour"),
            std::string::npos);
  EXPECT_NE(error_of_edit([](auto& j) {
              j["paint_pots"][0]["rgb"] = {2, 0, 0};
            }).find("rgb"),
            std::string::npos);
  EXPECT_NE(error_of_edit([](auto& j) {
              j["arm"]["base_pose"]["xyz_m"] = {0, 0};
            }).find("base_pose.xyz_m"),
            std::string::npos);
  EXPECT_THROW((void)parse_scene("{not json", studio_dir()), std::invalid_argument);
  // nlohmann reports a number beyond double as out_of_range (fuzz/corpus/scene/regress-1e3000).
  EXPECT_THROW((void)parse_scene(R"({"arm": 1e3000})", studio_dir()), std::invalid_argument);
  EXPECT_THROW((void)load_scene(studio_dir() / "absent.json"), std::invalid_argument);
}

TEST(Scene, AMountedToolReplacesTheToolLinkAndIsChecked) {
  nlohmann::json j = nlohmann::json::parse(scene_text());
  j["arm"].erase("tool_link");
  j["tool"] = {{"mount_link", "flange_link"}, {"tcp_mm", 100.0}};
  const Scene scene = parse_scene(j.dump(), studio_dir());
  ASSERT_TRUE(scene.tool.has_value());
  EXPECT_EQ(scene.arm.tool_link, kToolTipLink);
  EXPECT_EQ(scene.tool->mount_link, "flange_link");
  EXPECT_DOUBLE_EQ(scene.tool->tcp_mm, 100.0);
  EXPECT_TRUE(scene.tool->mesh.empty()) << "the default brush";
  // On the studio's own arm the brush is mounted a second time, at the flange.
  RobotLoadOptions no_meshes;
  no_meshes.load_visual_meshes = false;
  const Arm arm = load_arm(scene, no_meshes);
  EXPECT_EQ(arm.chain.tip_link(), kToolTipLink);
  EXPECT_EQ(
      arm.model.links[static_cast<std::size_t>(arm.model.link_index(kToolLink))].visuals.size(),
      2U);

  EXPECT_NE(error_of_edit([](auto& j) {
              j["tool"] = {{"mount_link", "flange_link"}};
            }).find("scene.arm.tool_link: not with scene.tool"),
            std::string::npos);
  EXPECT_NE(error_of_edit([](auto& j) {
              j["arm"].erase("tool_link");
              j["tool"] = {{"mount_link", "flange_link"}, {"tcp_mm", -1}};
            }).find("scene.tool.tcp_mm"),
            std::string::npos);
  EXPECT_NE(error_of_edit([](auto& j) {
              j["arm"].erase("tool_link");
              j["tool"] = {{"flange", "x"}};
            }).find("scene.tool: unknown field 'flange'"),
            std::string::npos);
  Scene elsewhere = scene;
  elsewhere.tool->mount_link = "no_such_link";
  EXPECT_THAT([&] { (void)load_arm(elsewhere, no_meshes); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr(
                  "scene.tool.mount_link: the arm has no link 'no_such_link'")));
}

}  // namespace
}  // namespace easel::sim
