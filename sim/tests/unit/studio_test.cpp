#include "easel/sim/studio.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "easel/robot/execution_plan.hpp"
#include "easel/sim/studio_layout.hpp"
#include "test_trajectories.hpp"

namespace easel::sim {
namespace {

planning::Trajectory single_stroke(double press_mm, double y_mm = 150.0) {
  planning::Trajectory t;
  t.canvas_width_mm = 400.0;
  t.canvas_height_mm = 300.0;
  t.brush_radius_mm = 3.0;
  t.motions.push_back({planning::MotionKind::dip, {}, 60.0, -1, 1});
  t.motions.push_back({planning::MotionKind::travel, {{150.0, y_mm, 10.0}}, 150.0, -1, -1});
  t.motions.push_back({planning::MotionKind::approach,
                       {{150.0, y_mm, 10.0}, {150.0, y_mm, -press_mm}},
                       30.0,
                       0,
                       1});
  t.motions.push_back({planning::MotionKind::paint,
                       {{150.0, y_mm, -press_mm}, {250.0, y_mm, -press_mm}},
                       60.0,
                       0,
                       1});
  t.motions.push_back(
      {planning::MotionKind::retract, {{250.0, y_mm, -press_mm}, {250.0, y_mm, 10.0}}, 30.0, 0, 1});
  return t;
}

TEST(Studio, ForceIsZeroOffTheCanvasAndRisesWithPressure) {
  std::vector<double> forces;
  std::vector<double> footprints;
  for (double press : {0.5, 1.5, 3.0}) {
    Studio studio = Studio::from_scene_file(test::default_scene_file());
    double footprint_sum = 0.0;
    int footprint_n = 0;
    ExecutionCallbacks cb;
    StudioOptions defaults;
    cb.on_state = [&](const StudioState& s) {
      if (s.motion == 3 && s.footprint_radius_mm > 0.0) {
        footprint_sum += s.footprint_radius_mm;
        ++footprint_n;
      }
    };
    const ExecutionReport r = studio.execute(single_stroke(press), cb);
    ASSERT_EQ(r.motions.size(), 5u);
    EXPECT_EQ(r.motions[1].max_force_n, 0.0) << "travel above the canvas";
    EXPECT_EQ(r.motions[0].max_force_n, 0.0) << "dip";
    EXPECT_GT(r.motions[3].contact_fraction, 0.9) << press;
    forces.push_back(r.motions[3].mean_force_n);
    footprints.push_back(footprint_n > 0 ? footprint_sum / footprint_n : 0.0);
    std::cout << "press " << press << " mm: force " << r.motions[3].mean_force_n << " N, footprint "
              << footprints.back() << " mm, rtf " << r.real_time_factor() << "\n";
    // The bristle spring sets the force: k x compression (the arm is stiff, so compression ~
    // press).
    EXPECT_NEAR(r.motions[3].mean_force_n, defaults.brush.stiffness_n_per_mm * press,
                0.3 * defaults.brush.stiffness_n_per_mm * press);
  }
  EXPECT_LT(forces[0], forces[1]);
  EXPECT_LT(forces[1], forces[2]);
  EXPECT_LT(footprints[0], footprints[1]);
  EXPECT_LT(footprints[1], footprints[2]);
}

TEST(Studio, ExecutesTheRobotPlanInTheTimeThePlanPredicts) {
  Studio studio = Studio::from_scene_file(test::default_scene_file());
  const auto trajectory = test::stroke_grid(400.0, 300.0, 2, 2, 50.0, 1.5, 3);
  const robot::ExecutionPlan plan = studio.plan(trajectory);
  // The plan is the robot module's, for the scene's studio as a UR driver would see it.
  const robot::ExecutionPlan ur = robot::build_execution_plan(
      trajectory, studio_layout(studio.scene(), studio.arm(), StudioOptions{}.moves));
  ASSERT_EQ(plan.segments.size(), ur.segments.size());
  ASSERT_EQ(plan.waypoint_count(), ur.waypoint_count());
  const ExecutionReport r = studio.execute(trajectory);
  EXPECT_EQ(r.plan_segments, static_cast<int>(plan.segments.size()));
  EXPECT_EQ(r.strokes_executed, 4);
  ASSERT_GT(r.planned_duration_s, 0.0);
  std::cout << "planned " << r.planned_duration_s << " s, simulated " << r.sim_time_s << " s\n";
  EXPECT_NEAR(r.sim_time_s / r.planned_duration_s, 1.0, 0.02);
  // It ends where the plan ends (the tracking of the joint motors, within a millimetre or two).
  const auto& last = plan.segments.back().waypoints.back();
  const Eigen::Vector3d end_world = studio.arm().base_pose * (last.position_mm / 1000.0);
  EXPECT_LT((studio.state().tool_pose.translation() - end_world).norm(), 0.002);
}

TEST(Studio, PaintsEveryStrokeAlongItsCentreline) {
  Studio studio = Studio::from_scene_file(test::default_scene_file());
  const auto plan = test::stroke_grid(400.0, 300.0, 2, 3, 50.0, 1.5, 3);
  std::vector<double> loads;
  ExecutionCallbacks cb;
  cb.on_state = [&](const StudioState& s) { loads.push_back(s.paint_load); };
  const ExecutionReport r = studio.execute(plan, cb);
  EXPECT_EQ(r.strokes_planned, 6);
  EXPECT_EQ(r.strokes_executed, 6);
  EXPECT_FALSE(r.stopped);
  const double error = mean_centreline_error_mm(plan, r);
  std::cout << "centreline error " << error << " mm, sim " << r.sim_time_s << " s, rtf "
            << r.real_time_factor() << "\n";
  EXPECT_LT(error, 1.0);
  EXPECT_GT(error, 0.0);

  // Paint lands on the stroke centres (pot 3 is blue) and not between the strokes.
  const cv::Mat image = studio.canvas_image();
  const double px = StudioOptions{}.paint.surface.px_per_mm;
  ASSERT_EQ(image.cols, static_cast<int>(400.0 * px));
  const auto pixel = [&](double x_mm, double y_mm) {
    return image.at<cv::Vec3b>(static_cast<int>(y_mm * px), static_cast<int>(x_mm * px));
  };
  const cv::Vec3b painted = pixel(400.0 / 6.0, 75.0);  // centre of the first stroke (x0 + 25, y)
  EXPECT_GT(painted[0], painted[2] + 40) << "blue paint expected, got " << painted;
  const cv::Vec3b blank = pixel(400.0 / 6.0, 150.0);  // between the rows
  EXPECT_GT(blank[2], 200);
  EXPECT_GT(blank[1], 200);

  // Load falls along the strokes (never refilled: one dip at the start) and stays within [0, 1].
  ASSERT_FALSE(loads.empty());
  EXPECT_DOUBLE_EQ(*std::max_element(loads.begin(), loads.end()), 1.0);
  EXPECT_LT(loads.back(), 0.75);
  EXPECT_GE(*std::min_element(loads.begin(), loads.end()), 0.0);
}

TEST(Studio, DipRestoresTheLoadAndWashCleansTheBrush) {
  Studio studio = Studio::from_scene_file(test::default_scene_file());
  auto plan = single_stroke(1.0);
  plan.motions.push_back({planning::MotionKind::dip, {}, 60.0, -1, 1});
  plan.motions.push_back({planning::MotionKind::wash, {}, 60.0, -1, -1});
  std::vector<StudioState> states;
  ExecutionCallbacks cb;
  cb.on_state = [&](const StudioState& s) { states.push_back(s); };
  (void)studio.execute(plan, cb);
  double after_stroke = 1.0, after_dip = 0.0;
  int colour_at_end = 99;
  for (const auto& s : states) {
    if (s.motion == 4) after_stroke = std::min(after_stroke, s.paint_load);
    if (s.motion == 5) after_dip = std::max(after_dip, s.paint_load);
  }
  colour_at_end = studio.state().colour;
  EXPECT_LT(after_stroke, 1.0);
  EXPECT_DOUBLE_EQ(after_dip, 1.0);
  EXPECT_EQ(colour_at_end, -1);
  EXPECT_DOUBLE_EQ(studio.state().paint_load, 0.0);
}

TEST(Studio, RefusesUnreachableStrokesAndBadTrajectories) {
  Scene far = load_scene(test::default_scene_file());
  far.canvas.pose.translation().x() += 1.5;
  Studio studio(far);
  try {
    (void)studio.execute(test::stroke_grid(400.0, 300.0, 1, 2, 20.0));
    FAIL() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("2 unreachable strokes (0-1)"), std::string::npos)
        << e.what();
  }
  Studio near = Studio::from_scene_file(test::default_scene_file());
  EXPECT_THROW((void)near.execute(test::stroke_grid(900.0, 300.0, 1, 1, 20.0)),
               std::invalid_argument);
  EXPECT_THROW((void)near.execute(test::stroke_grid(400.0, 300.0, 1, 1, 20.0, 1.0, 42)),
               std::invalid_argument);
}

TEST(Studio, StopEndsEarlyAndPauseHoldsTime) {
  Studio studio = Studio::from_scene_file(test::default_scene_file());
  const auto plan = test::stroke_grid(400.0, 300.0, 2, 2, 30.0);
  int calls = 0;
  ExecutionCallbacks cb;
  cb.on_state = [&](const StudioState&) {
    if (++calls == 20) studio.stop();
  };
  const ExecutionReport stopped = studio.execute(plan, cb);
  EXPECT_TRUE(stopped.stopped);
  EXPECT_LT(stopped.strokes_executed, 4);

  Studio paused_studio = Studio::from_scene_file(test::default_scene_file());
  std::atomic<bool> was_paused{false};
  std::thread resumer;
  double time_at_pause = -1.0;
  ExecutionCallbacks pcb;
  pcb.on_state = [&](const StudioState& s) {
    if (!was_paused && s.time_s > 1.0) {
      was_paused = true;
      time_at_pause = s.time_s;
      paused_studio.pause();
      resumer = std::thread([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        // While paused the published state stays at the pause time.
        EXPECT_NEAR(paused_studio.state().time_s, time_at_pause, 1e-9);
        paused_studio.resume();
      });
    }
  };
  const ExecutionReport resumed =
      paused_studio.execute(test::stroke_grid(400.0, 300.0, 1, 1, 30.0), pcb);
  resumer.join();
  EXPECT_TRUE(was_paused);
  EXPECT_FALSE(resumed.stopped);
  EXPECT_EQ(resumed.strokes_executed, 1);
  EXPECT_GT(resumed.wall_time_s, 0.1);
}

}  // namespace
}  // namespace easel::sim
