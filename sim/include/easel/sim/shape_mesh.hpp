#pragma once
// Triangle meshes for URDF primitives (box, cylinder, sphere) and the studio's containers, so
// recorders and renderers can treat every visual as a mesh.

#include "easel/sim/robot_model.hpp"
#include "easel/sim/scene.hpp"

namespace easel::sim {

struct TessellationOptions {
  int segments = 24;  ///< around a cylinder's axis or a sphere's pole axis; at least 3
  int rings = 12;     ///< from pole to pole of a sphere; at least 2
};

/// The shape as triangles in its geometry frame (metres), outward-facing counter-clockwise winding.
/// A MeshShape is returned as it is. Throws std::invalid_argument for segments < 3 or rings < 2.
[[nodiscard]] TriangleMesh shape_mesh(const Shape& shape, const TessellationOptions& options = {});

/// A paint pot or the water cup as its scene draws it: its mesh file, or else a cylinder of its
/// radius and depth standing on its base centre, open at the top so what it holds shows.
[[nodiscard]] TriangleMesh container_mesh(const Container& container,
                                          const TessellationOptions& options = {});

}  // namespace easel::sim
