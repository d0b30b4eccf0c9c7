#pragma once
// Synthetic trajectories and a studio for the robot tests (project-made data, no shared files).

#include <cmath>
#include <numbers>

#include "easel/planning/trajectory.hpp"
#include "easel/robot/calibration.hpp"
#include "easel/robot/studio.hpp"

namespace easel::robot::test {

/// A canvas on a slightly tilted table, calibrated the way a user would: three touched corners.
inline StudioLayout test_studio() {
  StudioLayout studio;
  const Eigen::Vector3d tl(350.0, -150.0, 20.0);
  const Eigen::Vector3d along_x = Eigen::Vector3d(0.0, 1.0, 0.02).normalized();
  const Eigen::Vector3d along_y = Eigen::Vector3d(1.0, 0.0, 0.0);
  CornerTouches touches{tl, tl + 300.0 * along_x, tl + 200.0 * along_y};
  studio.canvas = calibrate_canvas(touches).calibration;
  studio.brush.offset_mm = {0.0, 0.0, 180.0};
  studio.paint_pots_mm = {{250.0, 250.0, 40.0}, {300.0, 250.0, 40.0}, {350.0, 250.0, 40.0}};
  studio.water_mm = Eigen::Vector3d(250.0, -250.0, 40.0);
  return studio;
}

/// A plotter's studio in GRBL's default machine space (X, Y, Z in [−travel, 0], the fake GRBL's
/// 400 × 300 × 100 mm): the canvas flat on the bed, x along +X, y along −Y, the brush pointing
/// down; two pots and the water cup at the right edge.
inline StudioLayout plotter_studio() {
  StudioLayout s;
  s.canvas.origin_mm = Eigen::Vector3d(-350.0, -30.0, -60.0);
  s.canvas.axes = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  s.canvas_width_mm = 300.0;
  s.canvas_height_mm = 200.0;
  s.paint_pots_mm = {{-25.0, -40.0, -50.0}, {-25.0, -90.0, -50.0}, {-25.0, -140.0, -50.0}};
  s.water_mm = Eigen::Vector3d(-25.0, -200.0, -50.0);
  s.container_clearance_mm = 25.0;
  s.dip_depth_mm = 10.0;
  s.canvas_clearance_mm = 30.0;
  return s;
}

/// `strokes` short curved strokes in `colours` colours: dip, strokes, wash, dip, strokes, …
inline planning::Trajectory test_trajectory(int strokes, int colours = 2, int points_per_stroke = 8,
                                            double speed_mm_s = 60.0) {
  using planning::Motion;
  using planning::MotionKind;
  planning::Trajectory t;
  t.canvas_width_mm = 300.0;
  t.canvas_height_mm = 200.0;
  t.brush_radius_mm = 3.0;
  int colour = -1;
  for (int s = 0; s < strokes; ++s) {
    const int c = s * colours / std::max(1, strokes);
    if (c != colour) {
      if (colour >= 0) t.motions.push_back(Motion{MotionKind::wash, {}, 50.0, -1, -1});
      colour = c;
      t.motions.push_back(Motion{MotionKind::dip, {}, 50.0, -1, colour});
    }
    const double x0 = 20.0 + 40.0 * (s % 6);
    const double y0 = 30.0 + 45.0 * (s / 6 % 4);
    t.motions.push_back(Motion{MotionKind::travel, {{x0, y0, 15.0}}, 120.0, -1, colour});
    t.motions.push_back(
        Motion{MotionKind::approach, {{x0, y0, 15.0}, {x0, y0, -0.5}}, 40.0, s, colour});
    Motion paint{MotionKind::paint, {}, speed_mm_s, s, colour};
    for (int i = 0; i < points_per_stroke; ++i) {
      const double u = static_cast<double>(i) / (points_per_stroke - 1);
      paint.points.push_back({x0 + 30.0 * u, y0 + 8.0 * std::sin(u * std::numbers::pi), -0.5});
    }
    t.motions.push_back(paint);
    const auto& last = paint.points.back();
    t.motions.push_back(
        Motion{MotionKind::retract, {last, {last.x_mm, last.y_mm, 15.0}}, 40.0, s, colour});
  }
  return t;
}

}  // namespace easel::robot::test
