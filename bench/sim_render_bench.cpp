// Offscreen rendering speed (EGL + OpenGL 3.3, llvmpipe on these machines) of the default studio at
// 640×480: arm visuals, table, canvas, pots and cup, colour + id buffers read back into cv::Mat.
// The floor measured in the same run is an empty scene (clear + read-back + flip only).
//
//   ./build/release/bench/easel_sim_render_bench
#include <benchmark/benchmark.h>

#include "easel/sim/arm.hpp"
#include "easel/sim/renderer.hpp"
#include "easel/sim/studio_render.hpp"

namespace {

using namespace easel;

sim::Camera studio_camera() {
  sim::Camera c;
  c.intrinsics = {640, 480, 560.0, 560.0, 319.5, 239.5};
  c.pose = sim::look_at({1.5, -0.9, 1.1}, {0.45, 0.0, 0.1});
  return c;
}

void BM_RenderStudio640x480(benchmark::State& state) {
  const sim::RendererProbe probe = sim::probe_renderer();
  if (!probe.available) {
    state.SkipWithError(probe.reason.c_str());
    return;
  }
  const auto scene = sim::load_scene(EASEL_SOURCE_DIR "/assets/studio/scene.json");
  const auto arm = sim::load_arm(scene);
  sim::Renderer r;
  const long triangles = sim::add_studio(r, scene, arm, arm.home).triangles;
  const auto cam = studio_camera();
  int visible = 0;
  for (auto _ : state) {
    const sim::RenderResult out = r.render(cam);
    visible = cv::countNonZero(out.ids);
    benchmark::DoNotOptimize(out.bgr.data);
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["triangles"] = static_cast<double>(triangles);
  state.counters["meshes"] = r.mesh_count();
  state.counters["object_px"] = visible;
  state.SetLabel(probe.gl_renderer);
}
BENCHMARK(BM_RenderStudio640x480)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

void BM_RenderEmpty640x480(benchmark::State& state) {
  const sim::RendererProbe probe = sim::probe_renderer();
  if (!probe.available) {
    state.SkipWithError(probe.reason.c_str());
    return;
  }
  sim::Renderer r;
  const auto cam = studio_camera();
  for (auto _ : state) {
    const sim::RenderResult out = r.render(cam);
    benchmark::DoNotOptimize(out.bgr.data);
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderEmpty640x480)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

}  // namespace

BENCHMARK_MAIN();
