#pragma once
// The execution plan (execution_plan.hpp) as G-code for a GRBL gantry or plotter: the same plan
// the UR driver and the simulated studio execute. The plan's base frame is the machine's
// coordinate frame (mm, Z up, the brush pointing down −Z): paint and transfer moves are G1 at the
// plan's speed, free-space (joint) moves are G0 rapids that rise before they cross and descend
// after, dwells are G4, and every segment ends with a short G4 that GRBL answers only once all
// motion before it has finished, so its `ok` acknowledges the segment as really done.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "easel/robot/execution_plan.hpp"
#include "easel/robot/grbl_protocol.hpp"

namespace easel::robot::grbl {

struct GcodeOptions {
  /// Moves in machine coordinates (G53 on every move), so the job does not depend on whatever
  /// work offset (G54, G92) is set on the controller. Off: work coordinates.
  bool machine_coordinates = true;
  int decimals = 3;  ///< digits after the point of positions (mm), 0…4
  /// The dwell that ends every segment (s, > 0: interface.md's synchronisation idiom, "G4 P0.01").
  double sync_dwell_s = 0.01;
};

/// Throws std::invalid_argument naming the option.
void validate(const GcodeOptions& options);

struct GcodeLine {
  std::string text;  ///< without terminator; at most kMaxLineChars
  int segment = -1;  ///< the plan segment it belongs to (−1: the preamble)
  /// Its `ok` arrives only when every motion before it has finished: segment `segment` is done.
  bool completes_segment = false;
};

/// The plan from `first_segment` on. `start` is where the tool is (machine frame), if known: the
/// first rapid rises before it crosses when the start is lower than its target (unknown: Z
/// first). The first line sets millimetres, absolute distances and feed per minute. Throws
/// std::invalid_argument naming the segment and waypoint of a line GRBL would refuse as too long.
[[nodiscard]] std::vector<GcodeLine> plan_gcode(const ExecutionPlan& plan,
                                                const GcodeOptions& options = {},
                                                std::size_t first_segment = 0,
                                                const std::optional<Eigen::Vector3d>& start = {});

/// The machine space GRBL's soft limits allow: [−$13x, 0] per axis after homing (GRBL's default
/// build), or [0, $13x] when built with HOMING_FORCE_SET_ORIGIN (`positive_space`).
struct TravelLimits {
  Eigen::Vector3d min_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_mm = Eigen::Vector3d::Zero();
};

/// From $130–$132; throws std::invalid_argument naming a missing or non-positive setting.
[[nodiscard]] TravelLimits travel_limits(const Settings& settings, bool positive_space = false);

/// Every waypoint of the plan within the limits (tolerance 1e-6 mm); otherwise a message naming the
/// first point outside, its axis, the limit and the setting. Empty when it all fits.
[[nodiscard]] std::string check_travel(const ExecutionPlan& plan, const TravelLimits& limits);

}  // namespace easel::robot::grbl
