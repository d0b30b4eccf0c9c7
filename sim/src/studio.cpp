#include "easel/sim/studio.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "physics_world.hpp"
#include "tool_path.hpp"

namespace easel::sim {
namespace {

// Physics needs collision geometry only; visual meshes (often the heavy ones) are for renderers.
RobotLoadOptions physics_load_options() {
  RobotLoadOptions o;
  o.load_visual_meshes = false;
  return o;
}

}  // namespace

struct Studio::Impl {
  Impl(Scene s, StudioOptions o)
      : scene(std::move(s)),
        options(std::move(o)),
        arm(load_arm(scene, physics_load_options())),
        physics(arm, scene, options.physics, options.brush) {
    reset_surface();
    last_state.joints = arm.home;
    last_state.tool_pose = arm.tool_pose(arm.home);
  }

  void reset_surface() {
    surface = options.surface_factory
                  ? options.surface_factory(scene.canvas.width_mm, scene.canvas.height_mm)
                  : std::make_unique<ModelPaintSurface>(
                        scene.canvas.width_mm, scene.canvas.height_mm, options.paint.surface);
    if (!surface) throw std::invalid_argument("StudioOptions.surface_factory returned no surface");
  }

  Eigen::Vector3d paint_rgb(int colour) const {
    if (colour >= 0 && static_cast<std::size_t>(colour) < palette.size())
      return palette[static_cast<std::size_t>(colour)];
    for (const auto& p : scene.paint_pots) {
      if (p.colour == colour) return p.rgb;
    }
    return Eigen::Vector3d::Zero();
  }

  void publish(const StudioState& s) {
    const std::lock_guard lock(state_mutex);
    last_state = s;
  }

  void wait_while_paused() {
    std::unique_lock lock(pause_mutex);
    pause_cv.wait(lock, [&] { return !paused.load() || stopping.load(); });
  }

  Scene scene;
  StudioOptions options;
  Arm arm;
  detail::PhysicsWorld physics;
  std::unique_ptr<PaintSurface> surface;
  std::vector<Eigen::Vector3d> palette;
  std::atomic<bool> paused{false};
  std::atomic<bool> stopping{false};
  std::mutex pause_mutex;
  std::condition_variable pause_cv;
  mutable std::mutex state_mutex;
  StudioState last_state;
  mutable std::mutex surface_mutex;
};

Studio::Studio(Scene scene, StudioOptions options)
    : impl_(std::make_unique<Impl>(std::move(scene), std::move(options))) {}
Studio Studio::from_scene_file(const std::filesystem::path& scene_file, StudioOptions options) {
  return Studio(load_scene(scene_file), std::move(options));
}
Studio::~Studio() = default;
Studio::Studio(Studio&&) noexcept = default;
Studio& Studio::operator=(Studio&&) noexcept = default;

const Scene& Studio::scene() const {
  return impl_->scene;
}
const Arm& Studio::arm() const {
  return impl_->arm;
}
void Studio::set_palette(std::vector<Eigen::Vector3d> rgb) {
  impl_->palette = std::move(rgb);
}

void Studio::pause() {
  impl_->paused = true;
}
void Studio::resume() {
  impl_->paused = false;
  impl_->pause_cv.notify_all();
}
void Studio::stop() {
  impl_->stopping = true;
  impl_->pause_cv.notify_all();
}

StudioState Studio::state() const {
  const std::lock_guard lock(impl_->state_mutex);
  return impl_->last_state;
}

cv::Mat Studio::canvas_image() const {
  const std::lock_guard lock(impl_->surface_mutex);
  return impl_->surface->image_bgr8();
}

void Studio::clear_canvas() {
  const std::lock_guard lock(impl_->surface_mutex);
  impl_->reset_surface();
}

ReachabilityReport Studio::check(const planning::Trajectory& trajectory) const {
  return check_reachability(trajectory, impl_->scene, impl_->arm, impl_->options.reachability);
}

ExecutionReport Studio::execute(const planning::Trajectory& trajectory,
                                const ExecutionCallbacks& callbacks) {
  Impl& s = *impl_;
  if (trajectory.canvas_width_mm > s.scene.canvas.width_mm + 1e-6 ||
      trajectory.canvas_height_mm > s.scene.canvas.height_mm + 1e-6) {
    throw std::invalid_argument("trajectory canvas " + std::to_string(trajectory.canvas_width_mm) +
                                " x " + std::to_string(trajectory.canvas_height_mm) +
                                " mm is larger than the scene's " +
                                std::to_string(s.scene.canvas.width_mm) + " x " +
                                std::to_string(s.scene.canvas.height_mm) + " mm");
  }
  for (const auto& m : trajectory.motions) {
    if (m.kind == planning::MotionKind::dip)
      (void)s.scene.pot_for(m.colour);  // throws naming the colour
  }
  const ReachabilityReport reach = check(trajectory);
  if (!reach.ok()) throw std::invalid_argument("trajectory refused: " + reach.summary());

  s.stopping = false;
  const auto wall_start = std::chrono::steady_clock::now();
  ExecutionReport report;
  report.strokes_planned = trajectory.stroke_count();
  report.motions.resize(trajectory.motions.size());
  for (std::size_t i = 0; i < trajectory.motions.size(); ++i) {
    report.motions[i].kind = trajectory.motions[i].kind;
    report.motions[i].stroke = trajectory.motions[i].stroke;
  }
  std::vector<long> steps_in_motion(trajectory.motions.size(), 0),
      contact_steps(trajectory.motions.size(), 0);
  std::vector<double> force_sum(trajectory.motions.size(), 0.0);

  const double dt = s.physics.dt();
  Eigen::VectorXd q_cmd = s.physics.joint_positions();
  const Eigen::Isometry3d start_pose = s.arm.tool_pose(q_cmd);
  const auto segments = detail::build_tool_path(
      trajectory, s.scene, s.options.paint, {start_pose.translation(), start_pose.linear().col(2)});
  StudioState state;
  {
    const std::lock_guard lock(s.state_mutex);
    state = s.last_state;
  }
  double time = state.time_s;
  Eigen::Vector2d last_dab(std::nan(""), std::nan(""));

  auto run_step = [&](const detail::PathPoint& target, int motion, bool is_motion) {
    if (s.paused) s.wait_while_paused();
    const IkResult ik = solve_ik(s.arm.chain, s.arm.world_target(target.position, target.axis),
                                 q_cmd, s.options.tracking_ik);
    const Eigen::VectorXd qd = (ik.q - q_cmd) / dt;
    q_cmd = ik.q;
    s.physics.step(q_cmd, qd);
    time += dt;
    ++report.steps;
    if (s.options.playback_rate > 0.0) {
      const auto due =
          wall_start +
          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
              std::chrono::duration<double>(report.steps * dt / s.options.playback_rate));
      std::this_thread::sleep_until(due);
    }

    const detail::ContactReading contact = s.physics.canvas_contact();
    const double compression_mm = s.physics.bristle_compression_m() * 1000.0;
    state.time_s = time;
    state.joints = s.physics.joint_positions();
    state.tool_pose = s.arm.tool_pose(state.joints);
    state.contact_force_n = contact.normal_force_n;
    state.bristle_compression_mm = compression_mm;
    state.motion = motion;
    state.stroke = motion >= 0 ? trajectory.motions[static_cast<std::size_t>(motion)].stroke : -1;
    state.footprint_radius_mm = 0.0;
    if (contact.touching) {
      const BrushOptions& b = s.options.brush;
      state.footprint_radius_mm = std::min(b.max_footprint_radius_mm,
                                           b.tip_radius_mm + b.footprint_growth * compression_mm);
      const planning::ToolPoint at = s.scene.canvas.to_canvas(contact.point_world);
      const Eigen::Vector2d here(at.x_mm, at.y_mm);
      const double moved = std::isnan(last_dab.x()) ? 0.0 : (here - last_dab).norm();
      last_dab = here;
      if (state.paint_load > 0.0 && state.colour >= 0) {
        const std::lock_guard lock(s.surface_mutex);
        s.surface->deposit({at.x_mm, at.y_mm, state.footprint_radius_mm, s.paint_rgb(state.colour),
                            s.options.paint.dab_opacity * state.paint_load, state.paint_load});
      }
      state.paint_load = std::max(0.0, state.paint_load - moved / s.options.paint.capacity_mm);
      if (motion >= 0 && is_motion) {
        auto& trace = report.motions[static_cast<std::size_t>(motion)];
        trace.contact_path.push_back({at.x_mm, at.y_mm, 0.0});
        trace.max_force_n = std::max(trace.max_force_n, contact.normal_force_n);
        force_sum[static_cast<std::size_t>(motion)] += contact.normal_force_n;
        ++contact_steps[static_cast<std::size_t>(motion)];
      }
    } else {
      last_dab = Eigen::Vector2d(std::nan(""), std::nan(""));
    }
    if (motion >= 0 && is_motion) ++steps_in_motion[static_cast<std::size_t>(motion)];
    if (report.steps % std::max(1, s.options.state_every_n_steps) == 0) {
      s.publish(state);
      if (callbacks.on_state) callbacks.on_state(state);
    }
  };

  int previous_motion = -1;
  auto finish_motion = [&](int motion) {
    if (motion < 0) return;
    auto& trace = report.motions[static_cast<std::size_t>(motion)];
    const auto mi = static_cast<std::size_t>(motion);
    trace.completed = true;
    trace.contact_fraction = steps_in_motion[mi] > 0
                                 ? static_cast<double>(contact_steps[mi]) / steps_in_motion[mi]
                                 : 0.0;
    trace.mean_force_n = contact_steps[mi] > 0 ? force_sum[mi] / contact_steps[mi] : 0.0;
    if (callbacks.on_motion_done) callbacks.on_motion_done(motion, trace);
  };

  for (const auto& seg : segments) {
    if (s.stopping) break;
    if (seg.is_motion && seg.motion != previous_motion) {
      finish_motion(previous_motion);
      previous_motion = seg.motion;
    }
    // Constant speed along the polyline; the last partial step lands exactly on the end point.
    for (std::size_t k = 0; k + 1 < seg.points.size() && !s.stopping; ++k) {
      const auto& a = seg.points[k];
      const auto& b = seg.points[k + 1];
      const double length = (b.position - a.position).norm();
      const int n = std::max(1, static_cast<int>(std::ceil(length / (seg.speed_m_s * dt))));
      for (int i = 1; i <= n && !s.stopping; ++i) {
        const double u = static_cast<double>(i) / n;
        detail::PathPoint p{a.position + u * (b.position - a.position),
                            ((1 - u) * a.axis + u * b.axis).normalized()};
        run_step(p, seg.motion, seg.is_motion);
      }
    }
    if (seg.points.empty()) continue;
    for (int i = 0; i < static_cast<int>(std::lround(seg.dwell_s / dt)) && !s.stopping; ++i) {
      run_step(seg.points.back(), seg.motion, seg.is_motion);
    }
    if (seg.at_end == detail::SegmentEvent::load) {
      state.paint_load = 1.0;
      state.colour = seg.colour;
    } else if (seg.at_end == detail::SegmentEvent::wash) {
      state.paint_load = 0.0;
      state.colour = -1;
    }
  }
  if (!s.stopping) finish_motion(previous_motion);
  report.stopped = s.stopping;
  s.publish(state);

  std::set<int> executed;
  std::set<int> incomplete;
  for (const auto& trace : report.motions) {
    if (trace.kind != planning::MotionKind::paint || trace.stroke < 0) continue;
    if (trace.completed && trace.contact_fraction >= 0.5) {
      executed.insert(trace.stroke);
    } else {
      incomplete.insert(trace.stroke);
    }
  }
  for (int k : incomplete)
    executed.erase(k);
  report.strokes_executed = static_cast<int>(executed.size());
  report.sim_time_s = static_cast<double>(report.steps) * dt;
  report.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return report;
}

double mean_centreline_error_mm(const planning::Trajectory& trajectory,
                                const ExecutionReport& report) {
  double sum = 0.0;
  long count = 0;
  const std::size_t n = std::min(trajectory.motions.size(), report.motions.size());
  for (std::size_t m = 0; m < n; ++m) {
    const auto& planned = trajectory.motions[m];
    if (planned.kind != planning::MotionKind::paint || planned.points.empty()) continue;
    for (const auto& p : report.motions[m].contact_path) {
      double best = std::hypot(p.x_mm - planned.points[0].x_mm, p.y_mm - planned.points[0].y_mm);
      for (std::size_t i = 0; i + 1 < planned.points.size(); ++i) {
        const Eigen::Vector2d a(planned.points[i].x_mm, planned.points[i].y_mm);
        const Eigen::Vector2d b(planned.points[i + 1].x_mm, planned.points[i + 1].y_mm);
        const Eigen::Vector2d q(p.x_mm, p.y_mm);
        const double len2 = (b - a).squaredNorm();
        const double t = len2 > 0 ? std::clamp((q - a).dot(b - a) / len2, 0.0, 1.0) : 0.0;
        best = std::min(best, (a + t * (b - a) - q).norm());
      }
      sum += best;
      ++count;
    }
  }
  return count > 0 ? sum / static_cast<double>(count) : 0.0;
}

}  // namespace easel::sim
