// The studio with the evaluation robots: the Bullet multibody is built from the UR5 and Panda
// descriptions (a tree with fingers, for the Panda), and each paints a short stroke on a canvas
// placed under its tool.
#include <gtest/gtest.h>

#include "easel/sim/recording.hpp"
#include "easel/sim/studio.hpp"
#include "easel/testing/test_support.hpp"
#include "glb_reader.hpp"
#include "test_trajectories.hpp"

namespace easel::sim {
namespace {

// `tool` is the URDF's own tool link, or the flange the default brush is mounted on (`mount`).
Scene scene_under_tool(const std::filesystem::path& urdf, const std::string& base,
                       const std::string& tool, std::vector<double> home, bool mount = false) {
  Scene scene = load_scene(test::default_scene_file());
  scene.arm.urdf = urdf;
  scene.arm.base_link = base;
  scene.arm.tool_link = tool;
  if (mount) {
    ToolMount brush;
    brush.mount_link = tool;
    scene.tool = brush;
    scene.arm.tool_link = kToolTipLink;
  }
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

// The default brush on the arm's flange: the tip is tcp_mm beyond the flange along its z, the
// arm paints with it, and the recording shows it (a node with the handle and the bristles).
void paint_with_the_mounted_brush(const Scene& scene, const std::string& flange) {
  Studio studio(scene);
  const Arm& arm = studio.arm();
  const KinematicChain to_flange(arm.model, scene.arm.base_link, flange);
  ASSERT_EQ(to_flange.dof(), arm.chain.dof()) << "the tool adds no joint";
  const Eigen::Isometry3d at_flange = to_flange.forward(arm.home);
  const Eigen::Isometry3d at_tip = arm.chain.forward(arm.home);
  EXPECT_NEAR((at_tip.translation() - at_flange.translation()).norm(), 0.145, 1e-9);
  EXPECT_NEAR((at_flange.linear().col(2) - at_tip.linear().col(2)).norm(), 0.0, 1e-9);

  SessionRecorder recorder(studio.scene(), studio.arm());
  const auto plan =
      test::stroke_grid(scene.canvas.width_mm, scene.canvas.height_mm, 1, 1, 40.0, 1.0, 0);
  const ExecutionReport r = studio.execute(plan, recorder_callbacks(recorder, plan));
  EXPECT_EQ(r.strokes_executed, 1);
  EXPECT_LT(mean_centreline_error_mm(plan, r), 1.0);
  const test::Glb g = test::parse_glb(recorder.to_glb_bytes());
  const int brush = g.node_named(std::string("link_") + kToolLink);
  ASSERT_GE(brush, 0) << "the brush is in the recording";
  EXPECT_EQ(g.json["nodes"][static_cast<std::size_t>(brush)]["children"].size(), 2U)
      << "handle and bristles";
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

TEST(SharedStudio, Ur5PaintsWithTheDefaultBrushOnItsFlange) {
  EASEL_REQUIRE_SHARED(dir, "data/ur5");
  paint_with_the_mounted_brush(scene_under_tool(dir / "urdf" / "ur5_robot.urdf", "base_link",
                                                "tool0", {0.0, -1.9, 1.9, -1.57, -1.57, 0.0}, true),
                               "tool0");
}

TEST(SharedStudio, PandaPaintsWithTheDefaultBrushOnItsHand) {
  EASEL_REQUIRE_SHARED(dir, "data/franka_panda");
  paint_with_the_mounted_brush(
      scene_under_tool(dir / "urdf" / "panda.urdf", "panda_link0", "panda_hand_tcp",
                       {0.0, 0.2, 0.0, -2.0, 0.0, 2.2, 0.785}, true),
      "panda_hand_tcp");
}

}  // namespace
}  // namespace easel::sim
