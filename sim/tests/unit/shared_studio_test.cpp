// The studio with the evaluation robots: the Bullet multibody is built from the UR5 and Panda
// descriptions (a tree with fingers, for the Panda), and each paints a short stroke on a canvas
// placed under its tool.
#include <gtest/gtest.h>

#include "easel/sim/studio.hpp"
#include "easel/testing/test_support.hpp"
#include "test_trajectories.hpp"

namespace easel::sim {
namespace {

Scene scene_under_tool(const std::filesystem::path& urdf, const std::string& base,
                       const std::string& tool, std::vector<double> home) {
  Scene scene = load_scene(test::default_scene_file());
  scene.arm.urdf = urdf;
  scene.arm.base_link = base;
  scene.arm.tool_link = tool;
  scene.arm.home_joints_rad = std::move(home);
  RobotLoadOptions collision_only;
  collision_only.load_visual_meshes = false;
  const Arm arm = load_arm(scene, collision_only);
  const Eigen::Vector3d tip = arm.tool_pose(arm.home).translation();
  // Canvas 200 x 150 mm centred 8 cm below the tool, flat, facing up (same orientation as the
  // default scene).
  scene.canvas.width_mm = 200.0;
  scene.canvas.height_mm = 150.0;
  const Eigen::Matrix3d r = scene.canvas.pose.linear();
  scene.canvas.pose.translation() =
      tip - Eigen::Vector3d(0, 0, 0.08) - r * Eigen::Vector3d(0.1, 0.075, 0.0);
  for (auto& pot : scene.paint_pots)
    pot.position_m = tip + Eigen::Vector3d(0.0, 0.12, -0.15);
  scene.water_cup.position_m = tip + Eigen::Vector3d(0.0, -0.15, -0.15);
  return scene;
}

void paint_one_stroke(const Scene& scene) {
  Studio studio(scene);
  const auto plan =
      test::stroke_grid(scene.canvas.width_mm, scene.canvas.height_mm, 1, 1, 40.0, 1.0, 0);
  const ExecutionReport r = studio.execute(plan);
  EXPECT_EQ(r.strokes_executed, 1);
  EXPECT_LT(mean_centreline_error_mm(plan, r), 1.0);
  EXPECT_GT(r.motions[2].mean_force_n, 0.1);
}

TEST(SharedStudio, Ur5PaintsAStroke) {
  EASEL_REQUIRE_SHARED(dir, "data/ur5");
  paint_one_stroke(scene_under_tool(dir / "urdf" / "ur5_robot.urdf", "base_link", "tool0",
                                    {0.0, -1.9, 1.9, -1.57, -1.57, 0.0}));
}

TEST(SharedStudio, PandaPaintsAStroke) {
  EASEL_REQUIRE_SHARED(dir, "data/franka_panda");
  paint_one_stroke(scene_under_tool(dir / "urdf" / "panda.urdf", "panda_link0", "panda_hand_tcp",
                                    {0.0, 0.2, 0.0, -2.0, 0.0, 2.2, 0.785}));
}

}  // namespace
}  // namespace easel::sim
