// Issue 8's acceptance run: a 400-stroke job in the physics studio, recorded through
// recorder_callbacks; the GLB validates with zero errors and holds one stroke per executed stroke.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <numbers>
#include <random>

#include "../unit/glb_reader.hpp"
#include "../unit/test_trajectories.hpp"
#include "easel/sim/recording.hpp"

namespace easel::sim {
namespace {

// Random gently curved strokes grouped by colour, with a dip every 150 mm painted and a wash
// between colours (the planner's shape of trajectory).
planning::Trajectory random_plan(double width_mm, double height_mm, int strokes, int colours,
                                 unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  planning::Trajectory t;
  t.canvas_width_mm = width_mm;
  t.canvas_height_mm = height_mm;
  t.brush_radius_mm = 3.0;
  const double refill_mm = 150.0, press = 1.0, hover = 10.0, margin = 30.0;
  double since_dip = refill_mm;
  for (int k = 0; k < strokes; ++k) {
    const int colour = k * colours / strokes;
    if (k > 0 && colour != (k - 1) * colours / strokes) {
      t.motions.push_back({planning::MotionKind::wash, {}, 60.0, -1, -1});
      since_dip = refill_mm;
    }
    if (since_dip >= refill_mm) {
      t.motions.push_back({planning::MotionKind::dip, {}, 60.0, -1, colour});
      since_dip = 0.0;
    }
    const double x = margin + u(rng) * (width_mm - 2 * margin);
    const double y = margin + u(rng) * (height_mm - 2 * margin);
    const double length = 20.0 + 40.0 * u(rng);
    const double bend = (u(rng) - 0.5) * 0.8;
    double a = u(rng) * 2 * std::numbers::pi;
    std::vector<planning::ToolPoint> pts{{x, y, -press}};
    for (int i = 0; i < 5; ++i) {
      a += bend / 5.0;
      pts.push_back({std::clamp(pts.back().x_mm + length / 5.0 * std::cos(a), 5.0, width_mm - 5.0),
                     std::clamp(pts.back().y_mm + length / 5.0 * std::sin(a), 5.0, height_mm - 5.0),
                     -press});
    }
    t.motions.push_back({planning::MotionKind::travel, {{x, y, hover}}, 200.0, -1, -1});
    t.motions.push_back(
        {planning::MotionKind::approach, {{x, y, hover}, pts.front()}, 40.0, k, colour});
    t.motions.push_back({planning::MotionKind::paint, pts, 80.0, k, colour});
    const auto end = pts.back();
    t.motions.push_back(
        {planning::MotionKind::retract, {end, {end.x_mm, end.y_mm, hover}}, 40.0, k, colour});
    since_dip += length;
  }
  return t;
}

TEST(Recording400, PhysicsJobRecordingValidatesAndCountsTheExecutedStrokes) {
  Studio studio = Studio::from_scene_file(test::default_scene_file());
  const auto plan =
      random_plan(studio.scene().canvas.width_mm, studio.scene().canvas.height_mm, 400, 6, 2026);
  SessionRecorder recorder(studio.scene(), studio.arm());
  const ExecutionReport report = studio.execute(plan, recorder_callbacks(recorder, plan));
  recorder.set_canvas_image(studio.canvas_image());
  EXPECT_EQ(report.strokes_executed, 400);
  EXPECT_EQ(recorder.stroke_count(), report.strokes_executed);

  const easel::testing::ScratchDir dir("easel-recording400");
  const auto start = std::chrono::steady_clock::now();
  recorder.write_glb(dir / "recording.glb");
  const double write_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const test::Glb g = test::parse_glb(test::read_bytes(dir / "recording.glb"));
  EXPECT_EQ(g.json["asset"]["extras"]["easel"]["strokes_executed"], report.strokes_executed);
  const auto& strokes = g.json["nodes"][static_cast<std::size_t>(g.node_named("strokes"))];
  EXPECT_EQ(static_cast<int>(strokes["children"].size()), report.strokes_executed);
  // At the last frame every stroke is shown: each one's last scale key is 1.
  int shown = 0;
  for (const auto& child : strokes["children"]) {
    const auto ch = g.channel(child.get<int>(), "scale");
    const auto times = g.floats(ch.input);
    const auto scale = g.floats(ch.output);
    if (times.back() <= static_cast<float>(recorder.duration_s()) && scale.back() == 1.0f) ++shown;
  }
  EXPECT_EQ(shown, report.strokes_executed);
  std::cout << "400-stroke job: " << report.sim_time_s << " s simulated, " << recorder.state_count()
            << " states, GLB " << std::filesystem::file_size(dir / "recording.glb")
            << " bytes written in " << write_s << " s\n";

  const int rc = test::run_gltf_validator(dir / "recording.glb", dir / "report.json");
  if (rc == 77) GTEST_SKIP() << "glTF validator not installed (scripts/install-deps)";
  EXPECT_EQ(rc, 0) << test::read_text(dir / "report.json");
}

}  // namespace
}  // namespace easel::sim
