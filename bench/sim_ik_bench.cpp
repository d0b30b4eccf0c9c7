// IK per trajectory waypoint on the default studio arm: each waypoint warm-starts from the previous
// solution, as the simulator and the reachability check do. Target: <= 50 us per waypoint.
//
//   ./build/release/bench/easel_sim_ik_bench
#include <benchmark/benchmark.h>

#include <cmath>

#include "easel/sim/arm.hpp"
#include "easel/sim/ik.hpp"
#include "easel/sim/scene.hpp"

namespace {

using namespace easel;

void BM_IkPerWaypoint(benchmark::State& state) {
  const sim::Scene scene = sim::load_scene(EASEL_SOURCE_DIR "/assets/studio/scene.json");
  const sim::Arm arm = sim::load_arm(scene);
  // A spiral over the canvas at 1 mm spacing: consecutive waypoints are close, like a painted
  // stroke's.
  std::vector<planning::ToolPoint> path;
  const double cx = scene.canvas.width_mm / 2, cy = scene.canvas.height_mm / 2;
  for (double s = 0.0; s < 3000.0; s += 1.0) {
    const double r = 20.0 + s / 30.0, a = s / r;
    path.push_back({cx + r * std::cos(a), cy + r * std::sin(a), -1.0});
  }
  Eigen::VectorXd q =
      sim::solve_ik(arm.chain, sim::canvas_target(arm, scene.canvas, path[0]), arm.home).q;
  std::size_t i = 0;
  int failures = 0;
  for (auto _ : state) {
    const sim::IkResult r =
        sim::solve_ik(arm.chain, sim::canvas_target(arm, scene.canvas, path[i]), q);
    failures += r.converged ? 0 : 1;
    q = r.q;
    i = (i + 1) % path.size();
    benchmark::DoNotOptimize(q.data());
  }
  state.counters["failures"] = failures;
}
BENCHMARK(BM_IkPerWaypoint)->Unit(benchmark::kMicrosecond);

void BM_IkColdStartFromHome(benchmark::State& state) {
  const sim::Scene scene = sim::load_scene(EASEL_SOURCE_DIR "/assets/studio/scene.json");
  const sim::Arm arm = sim::load_arm(scene);
  const planning::ToolPoint corner{10.0, 10.0, 0.0};
  for (auto _ : state) {
    const sim::IkResult r =
        sim::solve_ik(arm.chain, sim::canvas_target(arm, scene.canvas, corner), arm.home);
    benchmark::DoNotOptimize(r.q.data());
  }
}
BENCHMARK(BM_IkColdStartFromHome)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
