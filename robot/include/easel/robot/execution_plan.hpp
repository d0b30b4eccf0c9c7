#pragma once
// A planned trajectory turned into what an arm executes: tool targets in the robot base frame,
// grouped into segments. A segment is the unit of progress and of recovery — a stroke (travel to
// it, approach, paint, retract), a dip or a wash. The controller acknowledges each finished
// segment; after a lost link the job resumes at the first unacknowledged segment, which is repeated
// from its start.

#include <Eigen/Core>
#include <vector>

#include "easel/planning/trajectory.hpp"
#include "easel/robot/studio.hpp"

namespace easel::robot {

struct Waypoint {
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();  ///< tool tip, robot base frame
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();     ///< tool orientation, base frame
  double speed_mm_s = 50.0;
  double blend_mm = 0.0;    ///< corner rounding allowed at this point (0: stop exactly here)
  bool joint_move = false;  ///< free-space move (movej): the path shape does not matter
  planning::MotionKind kind = planning::MotionKind::travel;
};

struct Segment {
  int stroke = -1;  ///< planned stroke index, −1 for dips, washes and trailing travel
  planning::MotionKind kind = planning::MotionKind::travel;  ///< paint, dip, wash or travel
  std::vector<Waypoint> waypoints;
};

struct ExecutionPlan {
  std::vector<Segment> segments;
  [[nodiscard]] int stroke_count() const;
};

struct ExecutionPlanOptions {
  double blend_mm = 1.0;  ///< maximum blend radius inside a paint polyline
  /// Blend radius is capped at this fraction of the shorter adjacent segment, so neighbouring
  /// blends never overlap (the UR controller rejects overlapping blends).
  double blend_fraction = 0.4;
  double max_speed_mm_s = 250.0;
  int max_segments = 65535;  ///< progress is counted in 16 bits on the wire
  /// How far paint points may lie outside the studio's canvas (when its size is known).
  double canvas_margin_mm = 2.0;
};

/// Throws std::invalid_argument naming the motion at fault (dip of a colour without a pot, a wash
/// without water, paint off the studio's canvas, speed ≤ 0 or above the limit, a stroke's motions
/// interleaved with another stroke's, too many segments).
[[nodiscard]] ExecutionPlan build_execution_plan(const planning::Trajectory& trajectory,
                                                 const StudioLayout& studio,
                                                 const ExecutionPlanOptions& options = {});

}  // namespace easel::robot
