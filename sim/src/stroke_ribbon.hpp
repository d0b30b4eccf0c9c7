#pragma once
// The mesh of a painted stroke: a disc or a round-capped ribbon along its polyline, lying just
// above the canvas.

#include <vector>

#include "easel/planning/trajectory.hpp"
#include "easel/sim/mesh.hpp"

namespace easel::sim::detail {

/// Douglas-Peucker in the canvas plane (x, y; z ignored): the fewest points of `path` within
/// `tolerance_mm` of it. Consecutive duplicates are dropped; the ends are kept.
[[nodiscard]] std::vector<planning::ToolPoint> simplify_polyline(
    const std::vector<planning::ToolPoint>& path, double tolerance_mm);

/// A path whose points all lie within this share of the width of their mean is a dab.
inline constexpr double kDabExtent = 0.1;

/// The stroke as the paint model lays it — discs of `width_mm` along the path — in canvas-frame
/// metres at z = -lift (canvas z points into the board). The path is simplified, and points closer
/// than `simplify_mm` (at least 1 µm) to the previous one are dropped. A dab (every point within
/// kDabExtent·width of the mean: the brush pressed in place, or dwelling) becomes one disc; any
/// other path a ribbon with round caps. No triangle of zero area is written.
[[nodiscard]] TriangleMesh stroke_ribbon(const std::vector<planning::ToolPoint>& path_mm,
                                         double width_mm, double lift_mm, double simplify_mm);

}  // namespace easel::sim::detail
