// Physics + painting speed of the simulated studio on a 400-stroke plan over the default scene, and
// the acceptance figures of that run: strokes executed, mean painted-centreline error, real-time
// factor (simulated seconds per wall-clock second; target >= 20). The same plan through SimArm
// (robot::ArmDriver: footprint pressing, callbacks), and with the translucent RasterPaintSurface
// instead of the default ModelPaintSurface (planning's paint model), measured in the same run.
//
//   ./build/release/bench/easel_sim_studio_bench
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "easel/sim/sim_arm.hpp"
#include "easel/sim/studio.hpp"

namespace {

using namespace easel;

// Random curved strokes grouped by colour, as a planner would emit them: a dip whenever the brush
// has painted `refill_mm` since the last one, and a wash between colours.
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
    const double x = margin + u(rng) * (width_mm - 2 * margin),
                 y = margin + u(rng) * (height_mm - 2 * margin);
    const double heading = u(rng) * 2 * M_PI, bend = (u(rng) - 0.5) * 0.8,
                 length = 20.0 + 40.0 * u(rng);
    std::vector<planning::ToolPoint> pts;
    double px = x, py = y, a = heading;
    pts.push_back({px, py, -press});
    for (int i = 0; i < 5; ++i) {
      a += bend / 5.0;
      px = std::clamp(px + length / 5.0 * std::cos(a), 5.0, width_mm - 5.0);
      py = std::clamp(py + length / 5.0 * std::sin(a), 5.0, height_mm - 5.0);
      pts.push_back({px, py, -press});
    }
    t.motions.push_back({planning::MotionKind::travel, {{x, y, hover}}, 200.0, -1, -1});
    t.motions.push_back(
        {planning::MotionKind::approach, {{x, y, hover}, pts.front()}, 40.0, k, colour});
    t.motions.push_back({planning::MotionKind::paint, pts, 80.0, k, colour});
    const auto& end = pts.back();
    t.motions.push_back(
        {planning::MotionKind::retract, {end, {end.x_mm, end.y_mm, hover}}, 40.0, k, colour});
    since_dip += length;
  }
  return t;
}

void BM_Studio400Strokes(benchmark::State& state) {
  const auto scene = sim::load_scene(EASEL_SOURCE_DIR "/assets/studio/scene.json");
  const auto plan = random_plan(scene.canvas.width_mm, scene.canvas.height_mm, 400, 6, 2026);
  sim::ExecutionReport report;
  double error = 0.0;
  for (auto _ : state) {
    sim::Studio studio(scene);
    report = studio.execute(plan);
    error = sim::mean_centreline_error_mm(plan, report);
    benchmark::DoNotOptimize(report.steps);
  }
  state.counters["strokes_planned"] = report.strokes_planned;
  state.counters["strokes_executed"] = report.strokes_executed;
  state.counters["centreline_err_mm"] = error;
  state.counters["sim_s"] = report.sim_time_s;
  state.counters["real_time_factor"] = report.real_time_factor();
  state.counters["us_per_step"] = 1e6 * report.wall_time_s / static_cast<double>(report.steps);
}
BENCHMARK(BM_Studio400Strokes)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

void BM_Studio400StrokesRasterSurface(benchmark::State& state) {
  const auto scene = sim::load_scene(EASEL_SOURCE_DIR "/assets/studio/scene.json");
  const auto plan = random_plan(scene.canvas.width_mm, scene.canvas.height_mm, 400, 6, 2026);
  sim::ExecutionReport report;
  for (auto _ : state) {
    sim::StudioOptions options;
    options.surface_factory = [](double w, double h) {
      return std::make_unique<sim::RasterPaintSurface>(w, h);
    };
    sim::Studio studio(scene, options);
    report = studio.execute(plan);
    benchmark::DoNotOptimize(report.steps);
  }
  state.counters["strokes_executed"] = report.strokes_executed;
  state.counters["real_time_factor"] = report.real_time_factor();
  state.counters["us_per_step"] = 1e6 * report.wall_time_s / static_cast<double>(report.steps);
}
BENCHMARK(BM_Studio400StrokesRasterSurface)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

// Through robot::ArmDriver: strokes acknowledged by on_stroke_done, force from the state stream.
void BM_SimArm400Strokes(benchmark::State& state) {
  const auto scene = sim::load_scene(EASEL_SOURCE_DIR "/assets/studio/scene.json");
  const auto plan = random_plan(scene.canvas.width_mm, scene.canvas.height_mm, 400, 6, 2026);
  robot::ExecutionResult result;
  sim::ExecutionReport report;
  double max_force_off_canvas = 0.0, planned_error = 0.0;
  for (auto _ : state) {
    sim::SimArm arm(scene);
    (void)arm.connect();
    robot::ExecuteCallbacks cb;
    cb.on_state = [&](const robot::ArmState& s) {
      if (s.stroke < 0)
        max_force_off_canvas = std::max(max_force_off_canvas, std::abs(s.wrench[2]));
    };
    result = arm.execute(plan, cb);
    report = arm.last_report();
    planned_error = sim::mean_centreline_error_mm(plan, report);
  }
  state.counters["strokes_planned"] = plan.stroke_count();
  state.counters["strokes_done"] = static_cast<double>(result.strokes_done.size());
  state.counters["centreline_err_mm"] = planned_error;
  state.counters["force_off_canvas_n"] = max_force_off_canvas;
  state.counters["real_time_factor"] = report.real_time_factor();
}
BENCHMARK(BM_SimArm400Strokes)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
