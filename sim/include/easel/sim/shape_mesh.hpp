#pragma once
// Triangle meshes for URDF primitives (box, cylinder, sphere), so recorders and renderers can treat
// every visual as a mesh.

#include "easel/sim/robot_model.hpp"

namespace easel::sim {

struct TessellationOptions {
  int segments = 24;  ///< around a cylinder's axis or a sphere's pole axis; at least 3
  int rings = 12;     ///< from pole to pole of a sphere; at least 2
};

/// The shape as triangles in its geometry frame (metres), outward-facing counter-clockwise winding.
/// A MeshShape is returned as it is. Throws std::invalid_argument for segments < 3 or rings < 2.
[[nodiscard]] TriangleMesh shape_mesh(const Shape& shape, const TessellationOptions& options = {});

}  // namespace easel::sim
