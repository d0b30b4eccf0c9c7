// SimArm: the simulated studio seen through robot::ArmDriver.

#include "easel/sim/sim_arm.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <opencv2/core.hpp>
#include <thread>

#include "test_trajectories.hpp"

namespace easel::sim {
namespace {

using robot::ErrorCode;

std::unique_ptr<SimArm> connected_arm(Scene scene = load_scene(test::default_scene_file())) {
  auto arm = std::make_unique<SimArm>(std::move(scene));
  EXPECT_TRUE(arm->connect().ok());
  return arm;
}

double max_abs_force(const robot::ArmState& s) {
  return std::max({std::abs(s.wrench[0]), std::abs(s.wrench[1]), std::abs(s.wrench[2])});
}

TEST(SimArm, RefusesToExecuteBeforeConnect) {
  SimArm arm(load_scene(test::default_scene_file()));
  EXPECT_EQ(arm.state().driver_state, robot::DriverState::disconnected);
  const auto r = arm.execute(test::stroke_grid(400.0, 300.0, 1, 1, 20.0), {});
  EXPECT_EQ(r.status.code, ErrorCode::not_connected);
  EXPECT_TRUE(r.strokes_done.empty());
}

TEST(SimArm, CapabilitiesComeFromTheScene) {
  auto arm = connected_arm();
  const auto c = arm->capabilities();
  EXPECT_EQ(c.degrees_of_freedom, arm->studio().arm().chain.dof());
  EXPECT_TRUE(c.force_sensing);
  // The default arm: 0.40 + 0.35 m links plus the wrist and brush; the canvas must be inside.
  EXPECT_GT(c.reach_mm, 750.0);
  EXPECT_LT(c.reach_mm, 1500.0);
  const BrushOptions b;
  EXPECT_NEAR(c.min_footprint_radius_mm,
              b.tip_radius_mm + b.footprint_growth * SimArmOptions{}.min_press_mm, 1e-12);
  EXPECT_NEAR(c.max_footprint_radius_mm, b.max_footprint_radius_mm, 1e-12);
}

TEST(SimArm, PressesEachPaintMotionForItsFootprint) {
  auto arm = connected_arm();
  auto plan = test::stroke_grid(400.0, 300.0, 1, 2, 20.0, 0.0);
  plan.motions[3].radius_mm = 3.4;  // stroke 0's paint motion
  plan.motions[7].radius_mm = 0.2;  // finer than the brush can paint
  const auto pressed = arm->pressed_for_footprints(plan);
  const BrushOptions b;
  const double press0 = (3.4 - b.tip_radius_mm) / b.footprint_growth;
  for (const auto& p : pressed.motions[3].points)
    EXPECT_NEAR(p.z_mm, -press0, 1e-12);
  EXPECT_NEAR(pressed.motions[2].points.back().z_mm, -press0, 1e-12) << "approach touches down";
  EXPECT_NEAR(pressed.motions[4].points.front().z_mm, -press0, 1e-12) << "retract lifts off";
  EXPECT_NEAR(pressed.motions[7].points.front().z_mm, -SimArmOptions{}.min_press_mm, 1e-12);
  EXPECT_DOUBLE_EQ(pressed.motions[1].points.front().z_mm, plan.motions[1].points.front().z_mm)
      << "travel is untouched";
  EXPECT_NEAR(arm->press_for_radius(100.0),
              (b.max_footprint_radius_mm - b.tip_radius_mm) / b.footprint_growth, 1e-12);
}

TEST(SimArm, ARetractThatStartsAtTheHoverHeightStillRises) {
  auto arm = connected_arm();
  auto plan = test::stroke_grid(400.0, 300.0, 1, 1, 20.0, 0.0);
  auto& retract = plan.motions[4];
  ASSERT_EQ(retract.kind, planning::MotionKind::retract);
  retract.points = {{retract.points.back().x_mm, retract.points.back().y_mm, 5.0}};
  const auto pressed = arm->pressed_for_footprints(plan);
  ASSERT_EQ(pressed.motions[4].points.size(), 1U);
  EXPECT_DOUBLE_EQ(pressed.motions[4].points.front().z_mm, 5.0) << "a hop's retract";
}

TEST(SimArm, ExecutesAndReportsStrokesInOrder) {
  auto arm = connected_arm();
  const cv::Mat blank = arm->sense_canvas().clone();
  std::vector<robot::StrokeProgress> progress;
  std::vector<robot::ArmState> states;
  int studio_states = 0, motions_done = 0;
  long joints_size = -1;
  arm->set_observers({[&](const StudioState& s) {
                        ++studio_states;
                        joints_size = s.joints.size();
                      },
                      [&](int, const MotionTrace&) { ++motions_done; }});
  robot::ExecuteCallbacks cb;
  cb.on_stroke_done = [&](const robot::StrokeProgress& p) { progress.push_back(p); };
  cb.on_state = [&](const robot::ArmState& s) { states.push_back(s); };
  const auto plan = test::stroke_grid(400.0, 300.0, 1, 3, 25.0, 1.5);
  const auto r = arm->execute(plan, cb);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_EQ(r.strokes_done, (std::vector<int>{0, 1, 2}));
  ASSERT_EQ(progress.size(), 3U);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(progress[static_cast<std::size_t>(i)].stroke, i);
    EXPECT_EQ(progress[static_cast<std::size_t>(i)].strokes_done, i + 1);
    EXPECT_EQ(progress[static_cast<std::size_t>(i)].strokes_total, 3);
  }
  // The state stream: executing, joints of the chain, force while painting and none in the air.
  ASSERT_FALSE(states.empty());
  double force_painting = 0.0, force_in_air = 0.0;
  for (const auto& s : states) {
    EXPECT_EQ(s.driver_state, robot::DriverState::executing);
    EXPECT_EQ(static_cast<int>(s.joints_rad.size()), arm->studio().arm().chain.dof());
    if (s.stroke < 0) force_in_air = std::max(force_in_air, max_abs_force(s));
  }
  for (const auto& s : states)
    force_painting = std::max(force_painting, max_abs_force(s));
  EXPECT_GT(force_painting, 0.2);
  EXPECT_DOUBLE_EQ(force_in_air, 0.0);
  EXPECT_EQ(arm->state().driver_state, robot::DriverState::idle);

  // The recorder's view: every studio state with the chain's joints, one trace per motion.
  EXPECT_EQ(studio_states, static_cast<int>(states.size()));
  EXPECT_EQ(joints_size, arm->studio().arm().chain.dof());
  EXPECT_EQ(motions_done, static_cast<int>(plan.motions.size()));
  const ExecutionReport report = arm->last_report();
  EXPECT_EQ(report.strokes_executed, 3);
  EXPECT_GT(report.sim_time_s, 0.0);

  // Sensing sees the paint; clearing gives the blank canvas back.
  const cv::Mat painted = arm->sense_canvas();
  ASSERT_EQ(painted.size(), blank.size());
  EXPECT_GT(cv::norm(painted, blank, cv::NORM_L1), 1000.0);
  EXPECT_NEAR(arm->canvas_px_per_mm(), blank.cols / 400.0, 1e-12);
  arm->clear_canvas();
  EXPECT_EQ(cv::norm(arm->sense_canvas(), blank, cv::NORM_L1), 0.0);
}

TEST(SimArm, ADabWithoutLengthIsPaintedAndCounted) {
  auto arm = connected_arm();
  auto plan = test::stroke_grid(400.0, 300.0, 1, 2, 20.0);
  plan.motions[3].points.resize(1);  // stroke 0 becomes a dab at its start
  plan.motions[4].points.front() = plan.motions[3].points.front();
  const auto r = arm->execute(plan, {});
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_EQ(r.strokes_done, (std::vector<int>{0, 1}));
  EXPECT_GT(arm->last_report().motions[3].contact_fraction, 0.5);
}

TEST(SimArm, StopPreemptsTheJob) {
  auto arm = connected_arm();
  std::atomic<int> done{0};
  robot::ExecuteCallbacks cb;
  cb.on_stroke_done = [&](const robot::StrokeProgress&) { ++done; };
  robot::ExecutionResult r;
  std::thread runner([&] { r = arm->execute(test::stroke_grid(400.0, 300.0, 2, 3, 25.0), cb); });
  while (done.load() < 1)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_TRUE(arm->stop().ok());
  runner.join();
  EXPECT_EQ(r.status.code, ErrorCode::preempted) << r.status.message;
  EXPECT_GE(r.strokes_done.size(), 1U);
  EXPECT_LT(r.strokes_done.size(), 6U);
  // The next job runs normally.
  const auto again = arm->execute(test::stroke_grid(400.0, 300.0, 1, 1, 20.0), {});
  EXPECT_TRUE(again.status.ok()) << again.status.message;
  EXPECT_EQ(again.strokes_done, std::vector<int>{0});
}

TEST(SimArm, PauseHoldsTheArmStillAndResumeFinishes) {
  auto arm = connected_arm();
  std::atomic<bool> painting{false};
  robot::ExecuteCallbacks cb;
  cb.on_state = [&](const robot::ArmState& s) {
    if (s.stroke >= 0) painting = true;
  };
  robot::ExecutionResult r;
  std::thread runner([&] { r = arm->execute(test::stroke_grid(400.0, 300.0, 1, 2, 30.0), cb); });
  while (!painting.load())
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ASSERT_TRUE(arm->pause().ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the step in flight lands
  const robot::ArmState held = arm->state();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const robot::ArmState later = arm->state();
  EXPECT_EQ(later.driver_state, robot::DriverState::paused);
  EXPECT_EQ(held.joints_rad, later.joints_rad);
  EXPECT_DOUBLE_EQ(held.controller_time_s, later.controller_time_s);
  ASSERT_TRUE(arm->resume().ok());
  runner.join();
  EXPECT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_EQ(r.strokes_done, (std::vector<int>{0, 1}));
  EXPECT_GT(arm->state().controller_time_s, later.controller_time_s);
}

TEST(SimArm, UnreachableTrajectoryIsAnInvalidGoalNamingTheStrokes) {
  Scene far = load_scene(test::default_scene_file());
  far.canvas.pose.translation().x() += 1.5;
  auto arm = connected_arm(far);
  const auto r = arm->execute(test::stroke_grid(400.0, 300.0, 1, 2, 20.0), {});
  EXPECT_EQ(r.status.code, ErrorCode::invalid_goal);
  EXPECT_NE(r.status.message.find("2 unreachable strokes (0-1)"), std::string::npos)
      << r.status.message;
  EXPECT_TRUE(r.strokes_done.empty());
  // A canvas larger than the studio's is refused the same way, naming the sizes.
  const auto big = arm->execute(test::stroke_grid(900.0, 300.0, 1, 1, 20.0), {});
  EXPECT_EQ(big.status.code, ErrorCode::invalid_goal);
  EXPECT_NE(big.status.message.find("larger than the scene"), std::string::npos)
      << big.status.message;
}

}  // namespace
}  // namespace easel::sim
