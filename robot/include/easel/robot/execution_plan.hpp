#pragma once
// A planned trajectory turned into what an arm executes: tool targets in the robot base frame,
// grouped into segments. A segment is the unit of progress and of recovery — a stroke (travel to
// it, approach, paint, retract), a dip or a wash. The controller acknowledges each finished
// segment; after a lost link the job resumes at the first unacknowledged segment, which is repeated
// from its start.
//
// One plan, two executors: the UR driver turns it into URScript moves (urscript.hpp) and the
// simulated studio tracks the same waypoints with the same speeds, accelerations, blends and
// dwells (motion_profile.hpp), so a simulated job's duration is the real arm's. Every move the arm
// makes is here, including the lifts off the canvas and the free-space transfers to the pots.

#include <Eigen/Core>
#include <vector>

#include "easel/planning/trajectory.hpp"
#include "easel/robot/studio.hpp"

namespace easel::robot {

/// What happens to the brush at a waypoint, after its dwell: the simulator's paint model acts on
/// it; a real brush simply is in the pot or the water then.
enum class BrushEvent { none, load, rinse };

/// The target of one move: the arm goes there from the previous waypoint (the first waypoint of a
/// plan, or of a resumption, from wherever the arm is, always as a joint move).
struct Waypoint {
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();  ///< tool tip, robot base frame
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();     ///< tool orientation, base frame
  double speed_mm_s = 50.0;                               ///< linear moves
  double acceleration_mm_s2 = 1200.0;                     ///< linear moves
  double blend_mm = 0.0;    ///< corner rounding allowed at this point (0: stop exactly here)
  bool joint_move = false;  ///< free-space move (movej): the path shape does not matter
  double dwell_s = 0.0;     ///< held here after arriving (such a point is never blended)
  BrushEvent event = BrushEvent::none;
  planning::MotionKind kind = planning::MotionKind::travel;
  int motion = -1;  ///< the trajectory motion this move belongs to
};

struct Segment {
  int stroke = -1;  ///< planned stroke index, −1 for dips, washes and trailing travel
  planning::MotionKind kind = planning::MotionKind::travel;  ///< paint, dip, wash or travel
  int colour = -1;                                           ///< the paint of a dip
  std::vector<Waypoint> waypoints;
};

struct ExecutionPlan {
  std::vector<Segment> segments;
  double joint_speed_rad_s = 1.05;         ///< every joint move (StudioMoves)
  double joint_acceleration_rad_s2 = 1.4;  ///< every joint move
  [[nodiscard]] int stroke_count() const;
  [[nodiscard]] std::size_t waypoint_count() const;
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
/// interleaved with another stroke's, too many segments). Adds what the trajectory leaves to the
/// studio: a lift of StudioMoves::canvas_clearance_mm off the canvas before every transfer to a
/// container, a joint move to that height above the canvas before painting resumes (and before the
/// first canvas point), and the moves in and out of every pot, cup and pad.
[[nodiscard]] ExecutionPlan build_execution_plan(const planning::Trajectory& trajectory,
                                                 const StudioLayout& studio,
                                                 const ExecutionPlanOptions& options = {});

}  // namespace easel::robot
