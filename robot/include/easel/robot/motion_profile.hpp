#pragma once
// How a controller executes an ExecutionPlan in time, as the UR controller does: every move
// follows a trapezoidal speed profile (accelerate, cruise, decelerate; a triangle when the move is
// too short to reach its speed); linear moves blended through their interior waypoints run as one
// move without stopping; a joint move is timed by its largest joint rotation. The simulated studio
// executes exactly these profiles, so its duration is the plan's duration on the real arm.

#include <cstddef>
#include <functional>
#include <vector>

#include "easel/robot/execution_plan.hpp"

namespace easel::robot {

/// A trapezoidal speed profile over `distance` (mm or rad) with peak `speed` and `acceleration`.
struct Trapezoid {
  double distance = 0.0;
  double speed = 1.0;
  double acceleration = 1.0;

  [[nodiscard]] double duration_s() const;
  /// Distance covered after t seconds (0 before the start, `distance` after the end).
  [[nodiscard]] double position(double t) const;
};

/// One move as the controller runs it: a joint move to a single waypoint, or a run of linear moves
/// through waypoints [first, last] of one segment, blended at every waypoint but the last.
struct PlannedMove {
  std::size_t segment = 0;
  std::size_t first = 0;  ///< waypoint indices in that segment
  std::size_t last = 0;
  bool joint = false;
  double speed = 0.0;         ///< mm/s, or rad/s for a joint move
  double acceleration = 0.0;  ///< mm/s², or rad/s² for a joint move
  double dwell_s = 0.0;       ///< held at the last waypoint
};

/// The plan's moves in order. The plan's first waypoint is a joint move whatever it says (the arm
/// may start anywhere), as URScript programs it (urscript.hpp).
[[nodiscard]] std::vector<PlannedMove> planned_moves(const ExecutionPlan& plan);

/// The largest joint rotation (rad) a joint move to `to` needs; `from` is null for the plan's
/// first move (from wherever the arm is).
using JointTravel = std::function<double(const Waypoint* from, const Waypoint& to)>;

/// The plan's duration (s) on a controller that follows these profiles: moves and dwells.
[[nodiscard]] double estimate_duration_s(const ExecutionPlan& plan,
                                         const JointTravel& joint_travel);

}  // namespace easel::robot
