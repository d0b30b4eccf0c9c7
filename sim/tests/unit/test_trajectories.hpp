#pragma once
// Synthetic trajectories for the sim tests: rows of short horizontal strokes over the canvas.

#include <filesystem>

#include "easel/planning/trajectory.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::sim::test {

inline std::filesystem::path default_scene_file() {
  return easel::testing::source_dir() / "assets" / "studio" / "scene.json";
}

/// `rows` x `cols` strokes, each `length_mm` long, pressed `press_mm` into the canvas, with
/// approach, retract and travel motions between them; one dip of `colour` before the first stroke.
inline planning::Trajectory stroke_grid(double width_mm, double height_mm, int rows, int cols,
                                        double length_mm, double press_mm = 1.0, int colour = 0) {
  planning::Trajectory t;
  t.canvas_width_mm = width_mm;
  t.canvas_height_mm = height_mm;
  t.brush_radius_mm = 3.0;
  t.motions.push_back({planning::MotionKind::dip, {}, 50.0, -1, colour});
  int stroke = 0;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c, ++stroke) {
      const double x0 = width_mm * (c + 0.5) / cols - length_mm / 2.0;
      const double y = height_mm * (r + 0.5) / rows;
      const double x1 = x0 + length_mm;
      const double xm = 0.5 * (x0 + x1);
      t.motions.push_back({planning::MotionKind::travel, {{x0, y, 10.0}}, 150.0, -1, -1});
      t.motions.push_back({planning::MotionKind::approach,
                           {{x0, y, 10.0}, {x0, y, -press_mm}},
                           40.0,
                           stroke,
                           colour});
      t.motions.push_back({planning::MotionKind::paint,
                           {{x0, y, -press_mm}, {xm, y + 2.0, -press_mm}, {x1, y, -press_mm}},
                           60.0,
                           stroke,
                           colour});
      t.motions.push_back({planning::MotionKind::retract,
                           {{x1, y, -press_mm}, {x1, y, 10.0}},
                           40.0,
                           stroke,
                           colour});
    }
  }
  return t;
}

}  // namespace easel::sim::test
