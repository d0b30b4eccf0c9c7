#include "tool_path.hpp"

#include "easel/sim/reachability.hpp"

namespace easel::sim::detail {
namespace {

class PathBuilder {
 public:
  PathBuilder(const Scene& scene, const PaintOptions& paint, const PathPoint& start)
      : scene_(scene), paint_(paint), current_(start) {}

  // A lifted transfer from the current point to `to`, or a straight one when both ends are clear of
  // surfaces.
  void transfer_to(const PathPoint& to, const Eigen::Vector3d& lift_at_end, int motion,
                   bool direct) {
    if ((to.position - current_.position).norm() < 5e-4) return;
    Segment s;
    s.motion = motion;
    s.speed_m_s = paint_.transfer_speed_mm_s / 1000.0;
    s.points.push_back(current_);
    if (!direct) {
      const double h = paint_.clearance_mm / 1000.0;
      s.points.push_back({current_.position + lift_ * h, current_.axis});
      s.points.push_back({to.position + lift_at_end * h, to.axis});
    }
    s.points.push_back(to);
    segments_.push_back(std::move(s));
    current_ = to;
  }

  void add_motion(const planning::Motion& m, int index) {
    const Eigen::Vector3d into = -scene_.canvas.outward_normal();
    const Eigen::Vector3d normal = scene_.canvas.outward_normal();
    if (m.kind == planning::MotionKind::dip || m.kind == planning::MotionKind::wash) {
      const bool dip = m.kind == planning::MotionKind::dip;
      Eigen::Vector3d base = scene_.water_cup.position_m;
      const Container& shape = dip ? scene_.pot : scene_.water_cup;
      if (dip) base = scene_.pot_for(m.colour).position_m;
      const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
      const PathPoint above{container_point(base, shape, -paint_.clearance_mm), down};
      const PathPoint inside{container_point(base, shape, paint_.dip_depth_mm), down};
      transfer_to(above, Eigen::Vector3d::Zero(), index, false);
      Segment s;
      s.motion = index;
      s.is_motion = true;
      s.speed_m_s = std::max(m.speed_mm_s, 1.0) / 1000.0;
      s.points = {above, inside};
      s.dwell_s = paint_.dwell_s;
      s.at_end = dip ? SegmentEvent::load : SegmentEvent::wash;
      s.colour = m.colour;
      segments_.push_back(std::move(s));
      Segment up;
      up.motion = index;
      up.speed_m_s = s.speed_m_s;
      up.points = {inside, above};
      segments_.push_back(std::move(up));
      current_ = above;
      lift_ = Eigen::Vector3d::UnitZ();
      on_canvas_side_ = false;
      return;
    }
    if (m.points.empty()) return;
    const PathPoint first{scene_.canvas.to_world(m.points.front()), into};
    const bool clear = m.points.front().z_mm > 0.0 && on_canvas_side_;
    transfer_to(first, normal, index, clear);
    Segment s;
    s.motion = index;
    s.is_motion = true;
    s.speed_m_s = std::max(m.speed_mm_s, 1.0) / 1000.0;
    for (const auto& p : m.points)
      s.points.push_back({scene_.canvas.to_world(p), into});
    // A dab (a paint motion without length) would take no step on the canvas: hold it there, so
    // it is pressed, leaves its footprint and is sensed like any stroke.
    if (m.kind == planning::MotionKind::paint) {
      double length = 0.0;
      for (std::size_t i = 1; i < s.points.size(); ++i)
        length += (s.points[i].position - s.points[i - 1].position).norm();
      if (length < 1e-4) s.dwell_s = paint_.dab_dwell_s;
    }
    current_ = {scene_.canvas.to_world(m.points.back()), into};
    segments_.push_back(std::move(s));
    lift_ = normal;
    on_canvas_side_ = m.points.back().z_mm > 0.0;
  }

  std::vector<Segment> take() { return std::move(segments_); }

 private:
  const Scene& scene_;
  const PaintOptions& paint_;
  PathPoint current_;
  Eigen::Vector3d lift_ = Eigen::Vector3d::UnitZ();
  bool on_canvas_side_ = false;
  std::vector<Segment> segments_;
};

}  // namespace

std::vector<Segment> build_tool_path(const planning::Trajectory& trajectory, const Scene& scene,
                                     const PaintOptions& paint, const PathPoint& start) {
  PathBuilder builder(scene, paint, start);
  for (std::size_t i = 0; i < trajectory.motions.size(); ++i)
    builder.add_motion(trajectory.motions[i], static_cast<int>(i));
  return builder.take();
}

}  // namespace easel::sim::detail
