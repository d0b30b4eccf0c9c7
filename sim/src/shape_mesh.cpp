#include "easel/sim/shape_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace easel::sim {
namespace {

TriangleMesh box_mesh(const Eigen::Vector3d& size) {
  TriangleMesh m;
  const Eigen::Vector3d h = 0.5 * size;
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                            (i & 4) ? h.z() : -h.z());
  }
  // Two triangles per face, counter-clockwise seen from outside.
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

TriangleMesh cylinder_mesh(double radius, double length, int segments) {
  TriangleMesh m;
  const double z0 = -0.5 * length;
  const double z1 = 0.5 * length;
  for (int i = 0; i < segments; ++i) {
    const double a = 2.0 * std::numbers::pi * i / segments;
    m.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), z0);
    m.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), z1);
  }
  const int bottom = static_cast<int>(m.vertices.size());
  m.vertices.emplace_back(0.0, 0.0, z0);
  m.vertices.emplace_back(0.0, 0.0, z1);
  const int top = bottom + 1;
  for (int i = 0; i < segments; ++i) {
    const int a0 = 2 * i;
    const int a1 = a0 + 1;
    const int b0 = 2 * ((i + 1) % segments);
    const int b1 = b0 + 1;
    m.triangles.emplace_back(a0, b0, a1);
    m.triangles.emplace_back(a1, b0, b1);
    m.triangles.emplace_back(bottom, b0, a0);
    m.triangles.emplace_back(top, a1, b1);
  }
  return m;
}

TriangleMesh sphere_mesh(double radius, int segments, int rings) {
  TriangleMesh m;
  m.vertices.emplace_back(0.0, 0.0, radius);
  for (int r = 1; r < rings; ++r) {
    const double polar = std::numbers::pi * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double a = 2.0 * std::numbers::pi * s / segments;
      m.vertices.emplace_back(radius * std::sin(polar) * std::cos(a),
                              radius * std::sin(polar) * std::sin(a), radius * std::cos(polar));
    }
  }
  const int south = static_cast<int>(m.vertices.size());
  m.vertices.emplace_back(0.0, 0.0, -radius);
  auto at = [&](int ring, int s) { return 1 + (ring - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) {
    m.triangles.emplace_back(0, at(1, s), at(1, s + 1));
    m.triangles.emplace_back(south, at(rings - 1, s + 1), at(rings - 1, s));
  }
  for (int r = 1; r + 1 < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      m.triangles.emplace_back(at(r, s), at(r + 1, s), at(r + 1, s + 1));
      m.triangles.emplace_back(at(r, s), at(r + 1, s + 1), at(r, s + 1));
    }
  }
  return m;
}

}  // namespace

TriangleMesh shape_mesh(const Shape& shape, const TessellationOptions& options) {
  if (options.segments < 3) {
    throw std::invalid_argument("TessellationOptions.segments: must be at least 3, got " +
                                std::to_string(options.segments));
  }
  if (options.rings < 2) {
    throw std::invalid_argument("TessellationOptions.rings: must be at least 2, got " +
                                std::to_string(options.rings));
  }
  struct Visitor {
    const TessellationOptions& o;
    TriangleMesh operator()(const BoxShape& b) const { return box_mesh(b.size); }
    TriangleMesh operator()(const CylinderShape& c) const {
      return cylinder_mesh(c.radius, c.length, o.segments);
    }
    TriangleMesh operator()(const SphereShape& s) const {
      return sphere_mesh(s.radius, o.segments, o.rings);
    }
    TriangleMesh operator()(const MeshShape& m) const { return m.mesh; }
  };
  return std::visit(Visitor{options}, shape);
}

TriangleMesh container_mesh(const Container& container, const TessellationOptions& options) {
  if (!container.mesh.empty()) return load_mesh(container.mesh);
  const double depth = container.depth_mm / 1000.0;
  TriangleMesh m = shape_mesh(CylinderShape{container.radius_mm / 1000.0, depth}, options);
  for (auto& v : m.vertices)
    v.z() += depth / 2.0;
  // No lid: a closed cylinder hid the paint and the water inside it.
  const auto top = [&](int i) {
    return m.vertices[static_cast<std::size_t>(i)].z() > depth - 1e-9;
  };
  std::erase_if(m.triangles,
                [&](const Eigen::Vector3i& t) { return top(t[0]) && top(t[1]) && top(t[2]); });
  return m;
}

}  // namespace easel::sim
