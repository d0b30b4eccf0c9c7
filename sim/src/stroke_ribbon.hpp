#pragma once
// The mesh of a painted stroke: a flat ribbon along its polyline, lying just above the canvas.

#include <vector>

#include "easel/planning/trajectory.hpp"
#include "easel/sim/mesh.hpp"

namespace easel::sim::detail {

/// Douglas-Peucker in the canvas plane (x, y; z ignored): the fewest points of `path` within
/// `tolerance_mm` of it. Consecutive duplicates are dropped; the ends are kept.
[[nodiscard]] std::vector<planning::ToolPoint> simplify_polyline(
    const std::vector<planning::ToolPoint>& path, double tolerance_mm);

/// A ribbon of `width_mm` along the (simplified) path, in canvas-frame metres at z = -lift (canvas
/// z points into the board). A path of one point becomes a square dab of side `width_mm`.
[[nodiscard]] TriangleMesh stroke_ribbon(const std::vector<planning::ToolPoint>& path_mm,
                                         double width_mm, double lift_mm, double simplify_mm);

}  // namespace easel::sim::detail
