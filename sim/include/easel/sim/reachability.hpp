#pragma once
// Checks, before anything moves, that the arm can put the brush on every point of a trajectory
// (with the brush axis along the canvas normal) and reach the paint pots and the water cup it
// needs.

#include <string>
#include <vector>

#include "easel/planning/trajectory.hpp"
#include "easel/robot/studio.hpp"
#include "easel/sim/arm.hpp"
#include "easel/sim/scene.hpp"

namespace easel::sim {

struct ReachabilityOptions {
  IkOptions ik;
  /// A point counts as reached when IK ends within this distance (and the axis within
  /// axis_tolerance_rad).
  double position_tolerance_m = 5e-4;
  double axis_tolerance_rad = 0.01;
};

struct UnreachablePoint {
  int motion = -1;  ///< index into Trajectory::motions
  int point = -1;   ///< index into Motion::points; -1 for a dip or wash
  int stroke = -1;
  double position_error_m = 0.0;
};

struct ReachabilityReport {
  std::vector<int> unreachable_strokes;  ///< sorted, distinct
  std::vector<UnreachablePoint> points;  ///< every failing point
  std::vector<int> unreachable_pots;     ///< colours whose pot cannot be reached
  bool water_cup_unreachable = false;

  [[nodiscard]] bool ok() const {
    return points.empty() && unreachable_pots.empty() && !water_cup_unreachable;
  }
  /// One short line for an error message, whatever the count: "3 unreachable strokes (4, 17-18);
  /// pots: 2", index ranges, at most eight of them ("… and 5 more ranges").
  [[nodiscard]] std::string summary() const;
};

/// Where the brush tip goes to dip into a container whose base centre is `base` (world):
/// `depth_into_mm` below the rim (negative: above it).
[[nodiscard]] Eigen::Vector3d container_point(const Eigen::Vector3d& base, const Container& shape,
                                              double depth_into_mm);

/// `moves` says how far above a pot's rim the brush waits before dipping.
[[nodiscard]] ReachabilityReport check_reachability(const planning::Trajectory& trajectory,
                                                    const Scene& scene, const Arm& arm,
                                                    const ReachabilityOptions& options = {},
                                                    const robot::StudioMoves& moves = {});

/// The studio's workspace without a plan: the brush on the canvas's four corners (at the
/// planner's default contact and hover heights, planning::ToolPathOptions) and every pot and the
/// water cup, as check_reachability checks them. What can be refused before any work: an arm
/// that cannot reach a corner will not reach every stroke of a plan that fills the canvas. The
/// report's "strokes" are the corners, numbered 0-3 (top-left, top-right, bottom-right,
/// bottom-left).
[[nodiscard]] ReachabilityReport check_workspace(const Scene& scene, const Arm& arm,
                                                 const ReachabilityOptions& options = {},
                                                 const robot::StudioMoves& moves = {});

}  // namespace easel::sim
