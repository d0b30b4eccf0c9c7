#include "easel/robot/execution_plan.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

namespace easel::robot {
namespace {

using planning::MotionKind;

std::string where(std::size_t i, const planning::Motion& m) {
  return "trajectory motion " + std::to_string(i) + " (" + planning::to_string(m.kind) + ")";
}

class Builder {
 public:
  Builder(const StudioLayout& studio, const ExecutionPlanOptions& options)
      : studio_(studio), options_(options) {}

  void add(std::size_t i, const planning::Motion& m) {
    check_speed(i, m);
    const int motion = static_cast<int>(i);
    switch (m.kind) {
      case MotionKind::travel:
        // Travel after a finished stroke belongs to whatever comes next.
        if (current_.stroke >= 0 && stroke_finished_) close();
        add_canvas_points(m, motion);
        break;
      case MotionKind::approach:
      case MotionKind::paint:
      case MotionKind::retract:
        add_stroke_part(i, m);
        break;
      case MotionKind::dip:
      case MotionKind::wash:
        if (current_.stroke >= 0) close();
        add_container(i, m);
        close();
        break;
    }
  }

  ExecutionPlan finish() {
    close();
    for (auto& s : plan_.segments)
      assign_blends(s);
    plan_.joint_speed_rad_s = studio_.joint_speed_rad_s;
    plan_.joint_acceleration_rad_s2 = studio_.joint_acceleration_rad_s2;
    return std::move(plan_);
  }

 private:
  void check_speed(std::size_t i, const planning::Motion& m) const {
    if (m.kind == MotionKind::dip || m.kind == MotionKind::wash) return;
    if (!(m.speed_mm_s > 0.0) || m.speed_mm_s > options_.max_speed_mm_s) {
      throw std::invalid_argument(where(i, m) + ": speed_mm_s " + std::to_string(m.speed_mm_s) +
                                  " is outside (0, " + std::to_string(options_.max_speed_mm_s) +
                                  "]");
    }
  }

  void add_stroke_part(std::size_t i, const planning::Motion& m) {
    if (m.stroke >= 0) {
      if (current_.stroke >= 0 && current_.stroke != m.stroke) close();
      if (done_strokes_.count(m.stroke)) {
        throw std::invalid_argument(where(i, m) + ": stroke " + std::to_string(m.stroke) +
                                    " continues after another stroke or a dip began");
      }
      current_.stroke = m.stroke;
      current_.kind = MotionKind::paint;
    } else if (m.kind == MotionKind::paint) {
      throw std::invalid_argument(where(i, m) + ": a paint motion needs a stroke index");
    }
    add_canvas_points(m, static_cast<int>(i));
    if (m.kind == MotionKind::paint) hold_a_dab(m, static_cast<int>(i));
    stroke_finished_ = m.kind == MotionKind::retract;
    if (stroke_finished_) close();
  }

  Waypoint canvas_waypoint(const planning::ToolPoint& p, const planning::Motion& m,
                           int motion) const {
    Waypoint w;
    w.position_mm = studio_.canvas.to_base(p.x_mm, p.y_mm, p.z_mm);
    w.axes = studio_.canvas.axes;
    w.speed_mm_s = m.speed_mm_s;
    w.acceleration_mm_s2 = studio_.tool_acceleration_mm_s2;
    w.kind = m.kind;
    w.motion = motion;
    return w;
  }

  void add_canvas_points(const planning::Motion& m, int motion) {
    if (m.points.empty()) return;
    if (in_free_space_) {
      // From a container (or wherever the arm starts): a joint move to the transit height above
      // the first canvas point, then straight down the canvas normal.
      Waypoint above = canvas_waypoint(m.points.front(), m, motion);
      above.position_mm -= studio_.canvas_clearance_mm * studio_.canvas.axes.col(2);
      above.joint_move = true;
      above.kind = MotionKind::travel;
      push(above);
      in_free_space_ = false;
    }
    for (const auto& p : m.points)
      push(canvas_waypoint(p, m, motion));
  }

  // A paint motion without length would take no time on the canvas: hold the brush down there, so
  // it is pressed, leaves its footprint and is sensed like any stroke.
  void hold_a_dab(const planning::Motion& m, int motion) {
    auto at = [&](std::size_t k) {
      return studio_.canvas.to_base(m.points[k].x_mm, m.points[k].y_mm, m.points[k].z_mm);
    };
    double length = 0.0;
    for (std::size_t k = 1; k < m.points.size(); ++k)
      length += (at(k) - at(k - 1)).norm();
    if (m.points.empty() || length >= 0.1) return;
    Waypoint w = canvas_waypoint(m.points.back(), m, motion);
    w.dwell_s = studio_.dab_dwell_s;
    current_.waypoints.push_back(w);
  }

  const Eigen::Vector3d& container_rim(std::size_t i, const planning::Motion& m) const {
    if (m.kind == MotionKind::dip) {
      const bool has_pot = m.colour >= 0 &&
                           static_cast<std::size_t>(m.colour) < studio_.paint_pots_mm.size() &&
                           studio_.paint_pots_mm[static_cast<std::size_t>(m.colour)].allFinite();
      if (!has_pot) {
        throw std::invalid_argument(where(i, m) + ": colour " + std::to_string(m.colour) +
                                    " has no paint pot (the studio has " +
                                    std::to_string(studio_.paint_pots_mm.size()) + ")");
      }
      return studio_.paint_pots_mm[static_cast<std::size_t>(m.colour)];
    }
    if (!studio_.water_mm) {
      throw std::invalid_argument(where(i, m) +
                                  ": the studio has no water cup (water_mm) to wash in");
    }
    return *studio_.water_mm;
  }

  void add_container(std::size_t i, const planning::Motion& m) {
    const Eigen::Vector3d rim = container_rim(i, m);
    const Eigen::Vector3d down = studio_.container_axes.col(2);  // the brush's pointing direction
    const Eigen::Vector3d above = rim - studio_.container_clearance_mm * down;
    const Eigen::Vector3d inside = rim + studio_.dip_depth_mm * down;
    const int motion = static_cast<int>(i);
    current_.kind = m.kind;
    current_.colour = m.kind == MotionKind::dip ? m.colour : -1;
    lift_off_the_canvas(m.kind, motion);
    auto add = [&](const Eigen::Vector3d& p, bool joint) -> Waypoint& {
      Waypoint w;
      w.position_mm = p;
      w.axes = studio_.container_axes;
      w.speed_mm_s = studio_.container_speed_mm_s;
      w.acceleration_mm_s2 = studio_.tool_acceleration_mm_s2;
      w.joint_move = joint;
      w.kind = m.kind;
      w.motion = motion;
      current_.waypoints.push_back(w);
      return current_.waypoints.back();
    };
    add(above, true);
    const int repeats = m.kind == MotionKind::wash ? std::max(1, studio_.wash_repeats) : 1;
    for (int r = 0; r < repeats; ++r) {
      Waypoint& bottom = add(inside, false);
      bottom.dwell_s = studio_.dwell_s;
      bottom.event = m.kind == MotionKind::dip ? BrushEvent::load : BrushEvent::rinse;
      add(above, false);
    }
    if (m.kind == MotionKind::wash && studio_.dry_mm) {
      // Blot the rinsed brush so the next dip does not thin the paint with water.
      const Eigen::Vector3d pad = *studio_.dry_mm;
      add(pad - studio_.container_clearance_mm * down, true);
      add(pad + studio_.dry_press_mm * down, false);
      add(pad - studio_.container_clearance_mm * down, false);
    }
    in_free_space_ = true;
  }

  // Straight back along the canvas normal before a free-space move, so the brush never swings
  // across the canvas (a joint move's tool path is not a line).
  void lift_off_the_canvas(MotionKind kind, int motion) {
    if (in_free_space_) return;
    const Waypoint* last = last_waypoint();
    if (last == nullptr) return;
    Waypoint w = *last;
    w.position_mm -= studio_.canvas_clearance_mm * studio_.canvas.axes.col(2);
    w.speed_mm_s = studio_.container_speed_mm_s;
    w.joint_move = false;
    w.dwell_s = 0.0;
    w.event = BrushEvent::none;
    w.kind = kind;
    w.motion = motion;
    current_.waypoints.push_back(w);
  }

  const Waypoint* last_waypoint() const {
    if (!current_.waypoints.empty()) return &current_.waypoints.back();
    if (!plan_.segments.empty()) return &plan_.segments.back().waypoints.back();
    return nullptr;
  }

  void push(const Waypoint& w) {
    // A motion usually starts where the previous one ended; a zero-length move would only stall.
    const Waypoint* last = last_waypoint();
    if (last != nullptr && (last->position_mm - w.position_mm).norm() < 1e-9 &&
        last->joint_move == w.joint_move && (last->axes - w.axes).norm() < 1e-9) {
      return;
    }
    current_.waypoints.push_back(w);
  }

  void close() {
    if (current_.stroke >= 0) done_strokes_.insert(current_.stroke);
    if (!current_.waypoints.empty()) {
      plan_.segments.push_back(std::move(current_));
      if (plan_.segments.size() > static_cast<std::size_t>(options_.max_segments)) {
        throw std::invalid_argument("trajectory: more than max_segments " +
                                    std::to_string(options_.max_segments) +
                                    " strokes, dips and washes; split the job");
      }
    }
    current_ = Segment{};
    stroke_finished_ = false;
  }

  void assign_blends(Segment& s) const {
    auto& w = s.waypoints;
    for (std::size_t i = 0; i < w.size(); ++i) {
      w[i].blend_mm = 0.0;
      if (i == 0 || i + 1 >= w.size()) continue;
      // Blend only inside one polyline of one kind: contact, lift-off, dwell and container moves
      // stop exactly.
      if (w[i].joint_move || w[i + 1].joint_move || w[i - 1].joint_move) continue;
      if (w[i].dwell_s > 0.0) continue;
      if (w[i - 1].kind != w[i].kind || w[i + 1].kind != w[i].kind) continue;
      const double shorter = std::min((w[i].position_mm - w[i - 1].position_mm).norm(),
                                      (w[i + 1].position_mm - w[i].position_mm).norm());
      w[i].blend_mm = std::min(options_.blend_mm, options_.blend_fraction * shorter);
    }
  }

  const StudioLayout& studio_;
  const ExecutionPlanOptions& options_;
  ExecutionPlan plan_;
  Segment current_;
  bool stroke_finished_ = false;
  bool in_free_space_ =
      true;  ///< the arm is away from the canvas (at the start, after a container)
  std::set<int> done_strokes_;
};

}  // namespace

int ExecutionPlan::stroke_count() const {
  int n = 0;
  for (const auto& s : segments)
    n += s.stroke >= 0 ? 1 : 0;
  return n;
}

std::size_t ExecutionPlan::waypoint_count() const {
  std::size_t n = 0;
  for (const auto& s : segments)
    n += s.waypoints.size();
  return n;
}

ExecutionPlan build_execution_plan(const planning::Trajectory& trajectory,
                                   const StudioLayout& studio,
                                   const ExecutionPlanOptions& options) {
  const bool size_known = studio.canvas_width_mm > 0.0 && studio.canvas_height_mm > 0.0;
  const double margin = options.canvas_margin_mm;
  if (size_known && (trajectory.canvas_width_mm > studio.canvas_width_mm + margin ||
                     trajectory.canvas_height_mm > studio.canvas_height_mm + margin)) {
    throw std::invalid_argument(
        "trajectory: planned for a " + std::to_string(trajectory.canvas_width_mm) + " x " +
        std::to_string(trajectory.canvas_height_mm) + " mm canvas, but the studio's canvas is " +
        std::to_string(studio.canvas_width_mm) + " x " + std::to_string(studio.canvas_height_mm) +
        " mm");
  }
  Builder builder(studio, options);
  for (std::size_t i = 0; i < trajectory.motions.size(); ++i) {
    const auto& motion = trajectory.motions[i];
    for (const auto& p : motion.points) {
      if (!std::isfinite(p.x_mm) || !std::isfinite(p.y_mm) || !std::isfinite(p.z_mm)) {
        throw std::invalid_argument(where(i, motion) + ": a point is not finite");
      }
      if (size_known && motion.kind == MotionKind::paint &&
          (p.x_mm < -margin || p.y_mm < -margin || p.x_mm > studio.canvas_width_mm + margin ||
           p.y_mm > studio.canvas_height_mm + margin)) {
        throw std::invalid_argument(where(i, motion) + ": point (" + std::to_string(p.x_mm) + ", " +
                                    std::to_string(p.y_mm) + ") mm is off the studio's canvas");
      }
    }
    builder.add(i, trajectory.motions[i]);
  }
  return builder.finish();
}

}  // namespace easel::robot
