// Offscreen rendering speed (EGL + OpenGL 3.3, llvmpipe on these machines) of the default studio at
// 640×480: arm visuals, table, canvas, pots and cup, colour + id buffers read back into cv::Mat.
// The floor measured in the same run is an empty scene (clear + read-back + flip only).
//
//   ./build/release/bench/easel_sim_render_bench
#include <benchmark/benchmark.h>

#include <iostream>

#include "easel/sim/arm.hpp"
#include "easel/sim/renderer.hpp"
#include "easel/sim/shape_mesh.hpp"

namespace {

using namespace easel;

sim::Camera studio_camera() {
  sim::Camera c;
  c.intrinsics = {640, 480, 560.0, 560.0, 319.5, 239.5};
  c.pose = sim::look_at({1.5, -0.9, 1.1}, {0.45, 0.0, 0.1});
  return c;
}

Eigen::Isometry3d at(const Eigen::Vector3d& t) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = t;
  return p;
}

// Every visual of the studio, posed at the arm's home configuration; returns the triangle count.
long add_studio(sim::Renderer& r, const sim::Scene& scene, const sim::Arm& arm) {
  long triangles = 0;
  std::uint32_t id = 1;
  std::vector<double> q(arm.model.joints.size(), 0.0);
  for (int i = 0; i < arm.chain.dof(); ++i)
    q[static_cast<std::size_t>(arm.chain.joints()[static_cast<std::size_t>(i)].model_joint)] =
        arm.home[i];
  const auto poses = sim::link_poses(arm.model, q);
  const int base = arm.model.link_index(arm.chain.base_link());
  const Eigen::Isometry3d root = arm.base_pose * poses[static_cast<std::size_t>(base)].inverse();
  for (std::size_t l = 0; l < arm.model.links.size(); ++l) {
    for (const auto& g : arm.model.links[l].visuals) {
      const auto mesh = sim::shape_mesh(g.shape);
      triangles += static_cast<long>(mesh.triangles.size());
      r.add_mesh(mesh, g.rgba.head<3>(), id++, root * poses[l] * g.origin);
    }
  }
  auto add = [&](const sim::TriangleMesh& m, const Eigen::Vector3d& rgb,
                 const Eigen::Isometry3d& p) {
    triangles += static_cast<long>(m.triangles.size());
    r.add_mesh(m, rgb, id++, p);
  };
  add(sim::load_mesh(scene.table.mesh), {0.55, 0.42, 0.30}, Eigen::Isometry3d::Identity());
  const Eigen::Vector3d board(scene.canvas.width_mm / 1000.0, scene.canvas.height_mm / 1000.0,
                              scene.canvas.thickness_mm / 1000.0);
  add(sim::shape_mesh(sim::BoxShape{board}), {0.96, 0.95, 0.92},
      scene.canvas.pose * at(0.5 * board));
  const auto pot = sim::load_mesh(scene.pot.mesh);
  for (const auto& p : scene.paint_pots)
    add(pot, p.rgb, at(p.position_m));
  add(sim::load_mesh(scene.water_cup.mesh), {0.8, 0.86, 0.92}, at(scene.water_cup.position_m));
  return triangles;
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
  const long triangles = add_studio(r, scene, arm);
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
