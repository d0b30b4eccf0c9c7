// The bundled 3-axis gantry (assets/gantry): its studio is the GRBL plotter's, its joints are the
// machine position, its IK is closed form, its axes (links with visuals only) follow their motors
// in Bullet, and a studio its fixed brush cannot face is refused as GrblDriver refuses it.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "easel/robot/studio_config.hpp"
#include "easel/sim/shape_mesh.hpp"
#include "easel/sim/sim_arm.hpp"
#include "easel/sim/studio.hpp"
#include "easel/sim/studio_layout.hpp"
#include "test_trajectories.hpp"

namespace easel::sim {
namespace {

std::filesystem::path gantry_scene_file() {
  return easel::testing::source_dir() / "assets" / "gantry" / "scene.json";
}

robot::StudioLayout plotter_studio() {
  return robot::load_studio_file(easel::testing::source_dir() / "assets" / "grbl" /
                                 "plotter-studio.json")
      .layout;
}

TEST(Gantry, ItsStudioIsThePlotterStudioInMachineCoordinates) {
  const Scene scene = load_scene(gantry_scene_file());
  const Arm arm = load_arm(scene);
  const robot::StudioLayout sim = studio_layout(scene, arm, {});
  const robot::StudioLayout real = plotter_studio();
  EXPECT_LT((sim.canvas.origin_mm - real.canvas.origin_mm).norm(), 1e-6);
  EXPECT_LT((sim.canvas.axes - real.canvas.axes).norm(), 1e-9);
  EXPECT_NEAR(sim.canvas_width_mm, real.canvas_width_mm, 1e-6);
  EXPECT_NEAR(sim.canvas_height_mm, real.canvas_height_mm, 1e-6);
  ASSERT_EQ(sim.paint_pots_mm.size(), real.paint_pots_mm.size());
  for (std::size_t c = 0; c < sim.paint_pots_mm.size(); ++c)
    EXPECT_LT((sim.paint_pots_mm[c] - real.paint_pots_mm[c]).norm(), 1e-6) << "pot " << c;
  ASSERT_TRUE(sim.water_mm && real.water_mm);
  EXPECT_LT((*sim.water_mm - *real.water_mm).norm(), 1e-6);

  // Joints (bridge Y, carriage X, Z slide) are the machine position in metres; the brush points
  // down -Z everywhere.
  ASSERT_EQ(arm.chain.dof(), 3);
  EXPECT_TRUE(arm.chain.translates_only());
  const Eigen::Isometry3d tip = arm.chain.forward(Eigen::Vector3d(-0.2, -0.1, -0.03));
  EXPECT_LT((tip.translation() - Eigen::Vector3d(-0.1, -0.2, -0.03)).norm(), 1e-12);
  EXPECT_LT((tip.linear().col(2) + Eigen::Vector3d::UnitZ()).norm(), 1e-12);
}

TEST(Gantry, IkIsClosedFormAndStaysInTheTravel) {
  const Arm arm = load_arm(load_scene(gantry_scene_file()));
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  const Eigen::VectorXd seed = arm.home;
  const IkResult inside = solve_ik(arm.chain, {{-0.321, -0.123, -0.0456}, down}, seed);
  EXPECT_TRUE(inside.converged);
  EXPECT_EQ(inside.iterations, 1);
  EXPECT_LT(inside.position_error_m, 1e-12);
  EXPECT_LT((inside.q - Eigen::Vector3d(-0.123, -0.321, -0.0456)).norm(), 1e-12);

  // 100 mm beyond the X travel: the carriage stops at its end, and says how far it is short.
  const IkResult beyond = solve_ik(arm.chain, {{-0.7, -0.2, -0.05}, down}, seed);
  EXPECT_FALSE(beyond.converged);
  EXPECT_DOUBLE_EQ(beyond.q[1], -0.6);
  EXPECT_NEAR(beyond.position_error_m, 0.1, 1e-12);

  // A brush axis 20 degrees off vertical cannot be had at any position.
  const Eigen::Vector3d tilted =
      Eigen::AngleAxisd(20.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()) * down;
  const IkResult turned = solve_ik(arm.chain, {{-0.3, -0.2, -0.05}, tilted}, seed);
  EXPECT_FALSE(turned.converged);
  EXPECT_LT(turned.position_error_m, 1e-12);
  EXPECT_NEAR(turned.axis_error_rad, 20.0 * M_PI / 180.0, 1e-9);
}

// Bullet solves a joint's motor and limits only in its link collider's island: the gantry's
// links have visuals only, and without the studio's placeholder colliders the axes stood still
// and Z fell under gravity, painting nothing.
TEST(Gantry, AxesWithVisualsOnlyFollowTheirMotorsAndPaint) {
  Studio studio = Studio::from_scene_file(gantry_scene_file());
  for (const auto& link : studio.arm().model.links)
    ASSERT_TRUE(link.collisions.empty()) << link.name << ": the case under test is no geometry";
  const Eigen::VectorXd lo = studio.arm().chain.lower_limits();
  const Eigen::VectorXd hi = studio.arm().chain.upper_limits();
  double worst_outside_m = 0.0;
  ExecutionCallbacks cb;
  cb.on_state = [&](const StudioState& s) {
    const Eigen::VectorXd outside = (s.joints - hi).cwiseMax(lo - s.joints).cwiseMax(0.0);
    worst_outside_m = std::max(worst_outside_m, outside.maxCoeff());
  };
  const planning::Trajectory plan = test::stroke_grid(400.0, 300.0, 2, 2, 60.0, 1.0, 3);
  const ExecutionReport r = studio.execute(plan, cb);
  EXPECT_EQ(r.strokes_executed, 4);
  EXPECT_LT(mean_centreline_error_mm(plan, r), 0.5);
  EXPECT_LT(worst_outside_m, 1e-3) << "every axis within its travel";
}

TEST(Gantry, AStudioItsBrushCannotFaceIsRefusedAsGrblRefusesIt) {
  Scene tilted = load_scene(gantry_scene_file());
  tilted.canvas.pose.linear() = Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()) *
                                tilted.canvas.pose.linear();
  try {
    Studio studio(tilted);
    FAIL() << "a canvas tilted 10 degrees accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("the brush cannot turn"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not within 8 degrees"), std::string::npos) << e.what();
  }
  // An arm that can turn its brush is not held to it.
  Scene arm_scene = load_scene(test::default_scene_file());
  arm_scene.canvas.pose.linear() =
      Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()) *
      arm_scene.canvas.pose.linear();
  EXPECT_NO_THROW(Studio{arm_scene});
}

TEST(Gantry, SimArmReportsItsTravelAsReach) {
  const auto arm = SimArm::from_scene_file(gantry_scene_file());
  const robot::Capabilities c = arm->capabilities();
  EXPECT_EQ(c.degrees_of_freedom, 3);
  // The farthest the tip gets from the machine's zero is the travel's diagonal.
  EXPECT_GE(c.reach_mm, std::sqrt(600.0 * 600.0 + 450.0 * 450.0 + 80.0 * 80.0));
  EXPECT_NEAR(c.max_joint_speed_rad_s, 0.15, 1e-12) << "m/s: the URDF's axis rate";
}

// The gantry's pots and cup have no meshes: the recorder and the renderer draw cylinders, open at
// the top so the paint and the water inside show in the replay (a lid hid them).
TEST(Gantry, ContainersWithoutMeshesAreOpenCylinders) {
  const Scene scene = load_scene(gantry_scene_file());
  ASSERT_TRUE(scene.pot.mesh.empty());
  const TriangleMesh pot = container_mesh(scene.pot);
  const double depth = scene.pot.depth_mm / 1000.0;
  int lid = 0;
  int floor = 0;
  for (const Eigen::Vector3i& t : pot.triangles) {
    const auto at = [&](double z) {
      return std::abs(pot.vertices[static_cast<std::size_t>(t[0])].z() - z) < 1e-12 &&
             std::abs(pot.vertices[static_cast<std::size_t>(t[1])].z() - z) < 1e-12 &&
             std::abs(pot.vertices[static_cast<std::size_t>(t[2])].z() - z) < 1e-12;
    };
    lid += at(depth) ? 1 : 0;
    floor += at(0.0) ? 1 : 0;
  }
  EXPECT_EQ(lid, 0);
  EXPECT_GE(floor, 3) << "it still has a bottom";
  EXPECT_NEAR(pot.max_corner().z(), depth, 1e-12);
  EXPECT_NEAR(pot.max_corner().x(), scene.pot.radius_mm / 1000.0, 1e-12);
}

}  // namespace
}  // namespace easel::sim
