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

#include "easel/robot/motion_profile.hpp"
#include "easel/robot/studio.hpp"
#include "easel/sim/studio_layout.hpp"
#include "physics_world.hpp"

namespace easel::sim {
namespace {

// Physics needs collision geometry only; visual meshes (often the heavy ones) are for renderers.
RobotLoadOptions physics_load_options() {
  RobotLoadOptions o;
  o.load_visual_meshes = false;
  return o;
}

// A chain that only translates (a gantry) cannot turn its brush: the studio must present the
// canvas and the containers along it, the check GrblDriver makes of a real gantry's studio.
void refuse_a_studio_the_brush_cannot_face(const Scene& scene, const Arm& arm,
                                           const robot::StudioMoves& moves) {
  if (!arm.chain.translates_only()) return;
  const Eigen::Vector3d brush_axis = arm.chain.forward(arm.home).linear().col(2);
  const std::string problem =
      robot::fixed_brush_problem(studio_layout(scene, arm, moves), brush_axis);
  if (!problem.empty()) throw std::invalid_argument("scene: " + problem);
}

}  // namespace

struct Studio::Impl {
  Impl(Scene s, StudioOptions o)
      : scene(std::move(s)),
        options(std::move(o)),
        arm(load_arm(scene, physics_load_options())),
        physics(arm, scene, options.physics, options.brush) {
    refuse_a_studio_the_brush_cannot_face(scene, arm, options.moves);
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

  class Run;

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
// The flags change under pause_mutex: set between the waiter's look at them and its sleep, the
// notification would be lost (a pause and resume from another thread mid-stroke).
void Studio::resume() {
  {
    const std::lock_guard lock(impl_->pause_mutex);
    impl_->paused = false;
  }
  impl_->pause_cv.notify_all();
}
void Studio::stop() {
  {
    const std::lock_guard lock(impl_->pause_mutex);
    impl_->stopping = true;
  }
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
  return check_reachability(trajectory, impl_->scene, impl_->arm, impl_->options.reachability,
                            impl_->options.moves);
}

ReachabilityReport Studio::check_workspace() const {
  return sim::check_workspace(impl_->scene, impl_->arm, impl_->options.reachability,
                              impl_->options.moves);
}

robot::ExecutionPlan Studio::plan(const planning::Trajectory& trajectory) const {
  const Impl& s = *impl_;
  return robot::build_execution_plan(trajectory, studio_layout(s.scene, s.arm, s.options.moves));
}

namespace {

IkTarget base_target(const robot::Waypoint& w) {
  return {w.position_mm / 1000.0, w.axes.col(2)};
}

}  // namespace

double Studio::estimate_duration_s(const robot::ExecutionPlan& plan) const {
  const Impl& s = *impl_;
  Eigen::VectorXd q = s.physics.joint_positions();
  auto joint_travel = [&](const robot::Waypoint* from, const robot::Waypoint& to) {
    if (from != nullptr) q = solve_ik(s.arm.chain, base_target(*from), q, s.options.tracking_ik).q;
    const Eigen::VectorXd goal =
        solve_ik(s.arm.chain, base_target(to), q, s.options.reachability.ik).q;
    const double travel = (goal - q).cwiseAbs().maxCoeff();
    q = goal;
    return travel;
  };
  return robot::estimate_duration_s(plan, joint_travel);
}

// One execution of a plan: the physics steps, the paint they deposit and the per-motion traces.
class Studio::Impl::Run {
 public:
  Run(Impl& s, const planning::Trajectory& trajectory, const ExecutionCallbacks& callbacks)
      : s_(s), trajectory_(trajectory), callbacks_(callbacks) {
    const std::lock_guard lock(s.state_mutex);
    state_ = s.last_state;
  }

  ExecutionReport operator()(const robot::ExecutionPlan& plan) {
    wall_start_ = std::chrono::steady_clock::now();
    start_report(plan);
    q_cmd_ = s_.physics.joint_positions();
    const Eigen::Isometry3d start = s_.arm.chain.forward(q_cmd_);
    from_position_m_ = start.translation();
    from_axis_ = start.linear().col(2);
    for (const robot::PlannedMove& move : robot::planned_moves(plan)) {
      if (s_.stopping) break;
      const robot::Segment& segment = plan.segments[move.segment];
      if (move.joint) {
        joint_move(segment.waypoints[move.first], move);
      } else {
        linear_run(segment, move);
      }
      finish_move(segment, move);
    }
    if (!s_.stopping) finish_motion(previous_motion_);
    return finish_report();
  }

 private:
  void start_report(const robot::ExecutionPlan& plan) {
    report_.strokes_planned = trajectory_.stroke_count();
    report_.plan_segments = static_cast<int>(plan.segments.size());
    report_.motions.resize(trajectory_.motions.size());
    for (std::size_t i = 0; i < trajectory_.motions.size(); ++i) {
      report_.motions[i].kind = trajectory_.motions[i].kind;
      report_.motions[i].stroke = trajectory_.motions[i].stroke;
    }
    steps_in_motion_.assign(trajectory_.motions.size(), 0);
    contact_steps_.assign(trajectory_.motions.size(), 0);
    force_sum_.assign(trajectory_.motions.size(), 0.0);
    time_ = state_.time_s;
  }

  // movej: every joint along its straight line in joint space, the largest rotation on the
  // trapezoidal profile, as a UR controller does.
  void joint_move(const robot::Waypoint& to, const robot::PlannedMove& move) {
    const Eigen::VectorXd start = q_cmd_;
    const Eigen::VectorXd goal =
        solve_ik(s_.arm.chain, base_target(to), start, s_.options.reachability.ik).q;
    const Eigen::VectorXd delta = goal - start;
    const robot::Trapezoid profile{delta.cwiseAbs().maxCoeff(), move.speed, move.acceleration};
    const double duration = profile.duration_s();
    const double dt = s_.physics.dt();
    const int n = std::max(1, static_cast<int>(std::ceil(duration / dt - 1e-9)));
    for (int i = 1; i <= n && !s_.stopping; ++i) {
      const double u = profile.distance > 0.0
                           ? profile.position(std::min(i * dt, duration)) / profile.distance
                           : 1.0;
      step(start + u * delta, to.motion);
    }
  }

  // Linear moves blended through their interior waypoints: one trapezoidal profile over the
  // polyline's length, the brush axis turning with the position along each piece.
  void linear_run(const robot::Segment& segment, const robot::PlannedMove& move) {
    std::vector<Eigen::Vector3d> points{from_position_m_};
    std::vector<Eigen::Vector3d> axes{from_axis_};
    std::vector<double> along{0.0};
    for (std::size_t k = move.first; k <= move.last; ++k) {
      points.push_back(segment.waypoints[k].position_mm / 1000.0);
      axes.push_back(segment.waypoints[k].axes.col(2));
      along.push_back(along.back() + (points.back() - points[points.size() - 2]).norm());
    }
    const robot::Trapezoid profile{along.back(), move.speed / 1000.0, move.acceleration / 1000.0};
    const double duration = profile.duration_s();
    const double dt = s_.physics.dt();
    const int n = std::max(1, static_cast<int>(std::ceil(duration / dt - 1e-9)));
    std::size_t piece = 1;
    for (int i = 1; i <= n && !s_.stopping; ++i) {
      const double at = profile.position(std::min(i * dt, duration));
      while (piece + 1 < points.size() && at > along[piece])
        ++piece;
      const double length = along[piece] - along[piece - 1];
      const double u = length > 0.0 ? std::clamp((at - along[piece - 1]) / length, 0.0, 1.0) : 1.0;
      const IkTarget target{points[piece - 1] + u * (points[piece] - points[piece - 1]),
                            ((1 - u) * axes[piece - 1] + u * axes[piece]).normalized()};
      const int motion = segment.waypoints[move.first + piece - 1].motion;
      step(solve_ik(s_.arm.chain, target, q_cmd_, s_.options.tracking_ik).q, motion);
    }
  }

  void finish_move(const robot::Segment& segment, const robot::PlannedMove& move) {
    const robot::Waypoint& last = segment.waypoints[move.last];
    const int dwell_steps = static_cast<int>(std::lround(move.dwell_s / s_.physics.dt()));
    for (int i = 0; i < dwell_steps && !s_.stopping; ++i)
      step(q_cmd_, last.motion);
    if (last.event == robot::BrushEvent::load) {
      state_.paint_load = 1.0;
      state_.colour = segment.colour;
    } else if (last.event == robot::BrushEvent::rinse) {
      state_.paint_load = 0.0;
      state_.colour = -1;
    }
    from_position_m_ = last.position_mm / 1000.0;
    from_axis_ = last.axes.col(2);
  }

  void step(const Eigen::VectorXd& q, int motion) {
    if (s_.paused) s_.wait_while_paused();
    if (motion != previous_motion_) {
      finish_motion(previous_motion_);
      previous_motion_ = motion;
    }
    const double dt = s_.physics.dt();
    const Eigen::VectorXd qd = (q - q_cmd_) / dt;
    q_cmd_ = q;
    s_.physics.step(q_cmd_, qd);
    time_ += dt;
    ++report_.steps;
    pace();
    sense(motion);
    if (report_.steps % std::max(1, s_.options.state_every_n_steps) == 0) {
      s_.publish(state_);
      if (callbacks_.on_state) callbacks_.on_state(state_);
    }
  }

  void pace() const {
    if (!(s_.options.playback_rate > 0.0)) return;
    const auto due = wall_start_ +
                     std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(static_cast<double>(report_.steps) *
                                                       s_.physics.dt() / s_.options.playback_rate));
    std::this_thread::sleep_until(due);
  }

  void sense(int motion) {
    const detail::ContactReading contact = s_.physics.canvas_contact();
    const double compression_mm = s_.physics.bristle_compression_m() * 1000.0;
    state_.time_s = time_;
    state_.joints = s_.physics.joint_positions();
    state_.tool_pose = s_.arm.tool_pose(state_.joints);
    state_.contact_force_n = contact.normal_force_n;
    state_.bristle_compression_mm = compression_mm;
    state_.motion = motion;
    state_.stroke = motion >= 0 ? trajectory_.motions[static_cast<std::size_t>(motion)].stroke : -1;
    state_.footprint_radius_mm = 0.0;
    if (motion >= 0) ++steps_in_motion_[static_cast<std::size_t>(motion)];
    if (!contact.touching) {
      last_dab_ = Eigen::Vector2d(std::nan(""), std::nan(""));
      return;
    }
    const BrushOptions& b = s_.options.brush;
    state_.footprint_radius_mm =
        std::min(b.max_footprint_radius_mm, b.tip_radius_mm + b.footprint_growth * compression_mm);
    const planning::ToolPoint at = s_.scene.canvas.to_canvas(contact.point_world);
    const Eigen::Vector2d here(at.x_mm, at.y_mm);
    const double moved = std::isnan(last_dab_.x()) ? 0.0 : (here - last_dab_).norm();
    last_dab_ = here;
    if (state_.paint_load > 0.0 && state_.colour >= 0) {
      const std::lock_guard lock(s_.surface_mutex);
      s_.surface->deposit({at.x_mm, at.y_mm, state_.footprint_radius_mm,
                           s_.paint_rgb(state_.colour),
                           s_.options.paint.dab_opacity * state_.paint_load, state_.paint_load});
    }
    state_.paint_load = std::max(0.0, state_.paint_load - moved / s_.options.paint.capacity_mm);
    if (motion < 0) return;
    const auto mi = static_cast<std::size_t>(motion);
    auto& trace = report_.motions[mi];
    trace.contact_path.push_back({at.x_mm, at.y_mm, 0.0});
    trace.contact_radius_mm.push_back(state_.footprint_radius_mm);
    trace.max_force_n = std::max(trace.max_force_n, contact.normal_force_n);
    force_sum_[mi] += contact.normal_force_n;
    ++contact_steps_[mi];
  }

  void finish_motion(int motion) {
    if (motion < 0) return;
    const auto mi = static_cast<std::size_t>(motion);
    auto& trace = report_.motions[mi];
    trace.completed = true;
    trace.contact_fraction =
        steps_in_motion_[mi] > 0
            ? static_cast<double>(contact_steps_[mi]) / static_cast<double>(steps_in_motion_[mi])
            : 0.0;
    trace.mean_force_n =
        contact_steps_[mi] > 0 ? force_sum_[mi] / static_cast<double>(contact_steps_[mi]) : 0.0;
    if (callbacks_.on_motion_done) callbacks_.on_motion_done(motion, trace);
  }

  ExecutionReport finish_report() {
    report_.stopped = s_.stopping;
    s_.publish(state_);
    std::set<int> executed;
    std::set<int> incomplete;
    for (const auto& trace : report_.motions) {
      if (trace.kind != planning::MotionKind::paint || trace.stroke < 0) continue;
      if (trace.completed && trace.contact_fraction >= 0.5) {
        executed.insert(trace.stroke);
      } else {
        incomplete.insert(trace.stroke);
      }
    }
    for (int k : incomplete)
      executed.erase(k);
    report_.strokes_executed = static_cast<int>(executed.size());
    report_.sim_time_s = static_cast<double>(report_.steps) * s_.physics.dt();
    report_.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
    return std::move(report_);
  }

  Impl& s_;
  const planning::Trajectory& trajectory_;
  const ExecutionCallbacks& callbacks_;
  ExecutionReport report_;
  StudioState state_;
  Eigen::VectorXd q_cmd_;
  Eigen::Vector3d from_position_m_ = Eigen::Vector3d::Zero();  ///< the previous target, base frame
  Eigen::Vector3d from_axis_ = -Eigen::Vector3d::UnitZ();
  double time_ = 0.0;
  int previous_motion_ = -1;
  Eigen::Vector2d last_dab_{std::nan(""), std::nan("")};
  std::vector<long> steps_in_motion_;
  std::vector<long> contact_steps_;
  std::vector<double> force_sum_;
  std::chrono::steady_clock::time_point wall_start_;
};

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
  const robot::ExecutionPlan execution_plan = plan(trajectory);
  const double planned = estimate_duration_s(execution_plan);
  if (callbacks.on_planned) callbacks.on_planned(planned);
  s.stopping = false;
  ExecutionReport report = Impl::Run(s, trajectory, callbacks)(execution_plan);
  report.planned_duration_s = planned;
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
