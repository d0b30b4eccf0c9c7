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
    switch (m.kind) {
      case MotionKind::travel:
        // Travel after a finished stroke belongs to whatever comes next.
        if (current_.stroke >= 0 && stroke_finished_) close();
        add_canvas_points(m);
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
    add_canvas_points(m);
    stroke_finished_ = m.kind == MotionKind::retract;
    if (stroke_finished_) close();
  }

  void add_canvas_points(const planning::Motion& m) {
    for (const auto& p : m.points) {
      Waypoint w;
      w.position_mm = studio_.canvas.to_base(p.x_mm, p.y_mm, p.z_mm);
      w.axes = studio_.canvas.axes;
      w.speed_mm_s = m.speed_mm_s;
      w.kind = m.kind;
      push(w);
    }
  }

  void add_container(std::size_t i, const planning::Motion& m) {
    Eigen::Vector3d rim;
    if (m.kind == MotionKind::dip) {
      if (m.colour < 0 || static_cast<std::size_t>(m.colour) >= studio_.paint_pots_mm.size()) {
        throw std::invalid_argument(where(i, m) + ": colour " + std::to_string(m.colour) +
                                    " has no paint pot (the studio has " +
                                    std::to_string(studio_.paint_pots_mm.size()) + ")");
      }
      rim = studio_.paint_pots_mm[static_cast<std::size_t>(m.colour)];
    } else {
      if (!studio_.water_mm) {
        throw std::invalid_argument(where(i, m) +
                                    ": the studio has no water cup (water_mm) to wash in");
      }
      rim = *studio_.water_mm;
    }
    const Eigen::Vector3d down = studio_.container_axes.col(2);  // the brush's pointing direction
    const Eigen::Vector3d above = rim - studio_.container_clearance_mm * down;
    const Eigen::Vector3d inside = rim + studio_.dip_depth_mm * down;
    current_.kind = m.kind;
    auto add = [&](const Eigen::Vector3d& p, bool joint) {
      Waypoint w;
      w.position_mm = p;
      w.axes = studio_.container_axes;
      w.speed_mm_s = studio_.container_speed_mm_s;
      w.joint_move = joint;
      w.kind = m.kind;
      push(w);
    };
    add(above, true);
    const int repeats = m.kind == MotionKind::wash ? std::max(1, studio_.wash_repeats) : 1;
    for (int r = 0; r < repeats; ++r) {
      add(inside, false);
      add(above, false);
    }
    if (m.kind == MotionKind::wash && studio_.dry_mm) {
      // Blot the rinsed brush so the next dip does not thin the paint with water.
      const Eigen::Vector3d pad = *studio_.dry_mm;
      add(pad - studio_.container_clearance_mm * down, true);
      add(pad + studio_.dry_press_mm * down, false);
      add(pad - studio_.container_clearance_mm * down, false);
    }
  }

  void push(const Waypoint& w) {
    // A motion usually starts where the previous one ended; a zero-length move would only stall.
    if (!current_.waypoints.empty() &&
        (current_.waypoints.back().position_mm - w.position_mm).norm() < 1e-9 &&
        current_.waypoints.back().joint_move == w.joint_move) {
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
      // Blend only inside one polyline of one kind: contact, lift-off and container moves stop
      // exactly.
      if (w[i].joint_move || w[i + 1].joint_move || w[i - 1].joint_move) continue;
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
  std::set<int> done_strokes_;
};

}  // namespace

int ExecutionPlan::stroke_count() const {
  int n = 0;
  for (const auto& s : segments)
    n += s.stroke >= 0 ? 1 : 0;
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
