#pragma once
// Triangle meshes with texture coordinates for the procedural scene objects: surfaces of
// revolution, spheres, tori, quads. uv follows Renderer::add_textured_mesh (u along the image's
// columns, v down its rows, both 0..1).

#include <Eigen/Geometry>
#include <utility>
#include <vector>

#include "easel/sim/mesh.hpp"

namespace easel::sim::scene_detail {

struct UvMesh {
  TriangleMesh mesh;
  std::vector<Eigen::Vector2d> uv;  ///< one per vertex
};

/// A profile {radius, height} from bottom to top turned about the z axis. u runs once around
/// (u = 0 and 1 on the +y side, so the seam faces away from a camera looking along +y, and u grows
/// from left to right as that camera sees it), v by height from the profile's top (0) to its
/// bottom (1), so texture bands are horizontal. A profile point with radius 0 closes the surface.
[[nodiscard]] UvMesh revolve(const std::vector<std::pair<double, double>>& profile, int segments);

/// A flat disc at height z, facing up, uv mapped to the square [0,1]² (centre at (0.5, 0.5)).
[[nodiscard]] UvMesh disc(double radius, double z, int segments);

/// Sphere about the origin, poles on z: u by longitude as in revolve(), v from the north pole.
[[nodiscard]] UvMesh sphere(double radius, int segments, int rings);

/// Part of a torus in the x-z plane around the origin: the tube's centre circle has radius
/// `major`, from angle `from_rad` to `to_rad` (0 = +x, counter-clockwise seen from -y).
[[nodiscard]] UvMesh torus_arc(double major, double minor, double from_rad, double to_rad,
                               int segments, int tube_segments);

/// A parallelogram corner + s·edge_u + t·edge_v, s, t in [0, 1], uv = (s, t).
[[nodiscard]] UvMesh quad(const Eigen::Vector3d& corner, const Eigen::Vector3d& edge_u,
                          const Eigen::Vector3d& edge_v);

/// Appends `b` (moved by `pose`) to `a`.
void append(UvMesh& a, const UvMesh& b,
            const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());

}  // namespace easel::sim::scene_detail
