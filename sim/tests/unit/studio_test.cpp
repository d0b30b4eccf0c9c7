#include "easel/sim/studio.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <opencv2/imgproc.hpp>
#include <thread>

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

}  // namespace
}  // namespace easel::sim
