#pragma once
// The mesh of a painted stroke: a disc or a round-capped ribbon along its polyline, lying just
// above the canvas.

#include <vector>

#include "easel/planning/trajectory.hpp"
#include "easel/sim/mesh.hpp"

namespace easel::sim::detail {

/// A brush footprint on the canvas: centre (canvas frame, mm) and radius.
struct Footprint {
  double x_mm = 0.0;
  double y_mm = 0.0;
  double radius_mm = 0.0;
};

/// Douglas-Peucker over (x, y, radius): the fewest footprints within `tolerance_mm` of the path,
/// so a footprint that grows or shrinks is kept like a corner. Consecutive duplicates are dropped;
/// the ends are kept.
[[nodiscard]] std::vector<Footprint> simplify_footprints(const std::vector<Footprint>& path,
                                                         double tolerance_mm);

/// simplify_footprints in the canvas plane alone (z ignored, returned as 0).
[[nodiscard]] std::vector<planning::ToolPoint> simplify_polyline(
    const std::vector<planning::ToolPoint>& path, double tolerance_mm);

/// A path whose points all lie within this share of the width of their mean is a dab.
inline constexpr double kDabExtent = 0.1;

/// The stroke as the paint model lays it — a disc at every footprint — in canvas-frame metres at
/// z = -lift (canvas z points into the board). The footprints are simplified, and those closer
/// than `simplify_mm` (at least 1 µm) to the previous one are merged into it (the larger radius
/// stays). A dab (every footprint within kDabExtent·width of their mean: the brush pressed in
/// place, or dwelling) becomes one disc of the largest footprint; any other path a ribbon as wide
/// as the footprint at each point, with round caps. No sliver triangle is written.
[[nodiscard]] TriangleMesh stroke_mesh(const std::vector<Footprint>& footprints, double lift_mm,
                                       double simplify_mm);

/// stroke_mesh with one footprint of `width_mm` all along `path_mm`.
[[nodiscard]] TriangleMesh stroke_ribbon(const std::vector<planning::ToolPoint>& path_mm,
                                         double width_mm, double lift_mm, double simplify_mm);

}  // namespace easel::sim::detail
