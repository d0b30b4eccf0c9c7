#pragma once
// Turns a trajectory into the tool path the studio tracks: world waypoints with a brush axis, a
// speed, and what happens at the end (a dip loads the brush, a wash cleans it). Transfers to the
// pots and the cup, and lifts between separated motions, are added here.

#include <Eigen/Core>
#include <vector>

#include "easel/planning/trajectory.hpp"
#include "easel/sim/scene.hpp"
#include "easel/sim/studio.hpp"

namespace easel::sim::detail {

struct PathPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< world, m
  Eigen::Vector3d axis = -Eigen::Vector3d::UnitZ();    ///< brush axis, unit
};

enum class SegmentEvent { none, load, wash };

struct Segment {
  std::vector<PathPoint> points;
  double speed_m_s = 0.05;
  int motion = -1;         ///< the trajectory motion it belongs to (transfers too)
  bool is_motion = false;  ///< false for added transfers and lifts
  SegmentEvent at_end = SegmentEvent::none;
  int colour = -1;
  double dwell_s = 0.0;  ///< hold at the last point, before the event
};

[[nodiscard]] std::vector<Segment> build_tool_path(const planning::Trajectory& trajectory,
                                                   const Scene& scene, const PaintOptions& paint,
                                                   const PathPoint& start);

}  // namespace easel::sim::detail
