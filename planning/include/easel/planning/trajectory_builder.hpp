#pragma once
// From a paint schedule to the tool path an arm driver executes (trajectory.hpp), in canvas
// millimetres. Per stroke: travel to above the start, approach (down to the hover height, then onto
// the canvas), paint, retract (back up to the hover height, then to the height of the next move).
// Between two strokes of one load the brush only hops over the canvas (hop_height_mm); it rises to
// the safe travel height only on its way to the pots and the water. Dips and washes are motions of
// their own; where the pots are is the driver's business.

#include "easel/planning/canvas_mapping.hpp"
#include "easel/planning/logistics.hpp"
#include "easel/planning/trajectory.hpp"

namespace easel::planning {

struct ToolPathOptions {
  double travel_height_mm = 20.0;  ///< z for moves to and from the pots and the water
  /// z for moves between two strokes with no dip or wash between them, in [approach_height_mm,
  /// travel_height_mm]. Lifting 20 mm and back at the approach speed is 1.3 s per stroke, two
  /// thirds of a short stroke's time; over a flat canvas the hover height clears it.
  double hop_height_mm = 5.0;
  double approach_height_mm = 5.0;  ///< hover z just before touching down and just after lifting
  double contact_z_mm = 0.0;        ///< z while painting (negative presses the bristles)
  double travel_speed_mm_s = 150.0;
  double approach_speed_mm_s = 30.0;
  double paint_speed_mm_s = 50.0;
};

/// Throws std::invalid_argument naming the field (heights out of order, non-positive speeds).
void validate(const ToolPathOptions& options);

[[nodiscard]] Trajectory build_trajectory(const PaintSchedule& schedule,
                                          const CanvasMapping& mapping,
                                          const ToolPathOptions& options = {});

}  // namespace easel::planning
