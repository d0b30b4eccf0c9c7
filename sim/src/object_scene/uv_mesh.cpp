#include "uv_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace easel::sim::scene_detail {
namespace {

constexpr double kPi = std::numbers::pi;

// Starting on +y puts the seam at the back for a camera looking along +y.
double longitude(int j, int segments) {
  return kPi / 2.0 + 2.0 * kPi * j / segments;
}

// A grid of (rows + 1) × (cols + 1) vertices already in `m`, starting at `first`, as triangles.
void grid_triangles(UvMesh& m, int first, int rows, int cols) {
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      const int a = first + i * (cols + 1) + j;
      const int b = a + 1;
      const int c = a + cols + 1;
      const int d = c + 1;
      m.mesh.triangles.emplace_back(a, c, b);
      m.mesh.triangles.emplace_back(b, c, d);
    }
  }
}

}  // namespace

UvMesh revolve(const std::vector<std::pair<double, double>>& profile, int segments) {
  if (profile.size() < 2 || segments < 3) {
    throw std::invalid_argument("revolve: need at least 2 profile points and 3 segments");
  }
  double bottom = profile.front().second;
  double top = bottom;
  for (const auto& [r, z] : profile) {
    bottom = std::min(bottom, z);
    top = std::max(top, z);
  }
  if (!(top > bottom)) throw std::invalid_argument("revolve: the profile has no height");
  UvMesh m;
  for (std::size_t i = 0; i < profile.size(); ++i) {
    const auto [r, z] = profile[i];
    for (int j = 0; j <= segments; ++j) {
      const double t = longitude(j, segments);
      m.mesh.vertices.emplace_back(r * std::cos(t), r * std::sin(t), z);
      m.uv.emplace_back(static_cast<double>(j) / segments, (top - z) / (top - bottom));
    }
  }
  grid_triangles(m, 0, static_cast<int>(profile.size()) - 1, segments);
  return m;
}

UvMesh disc(double radius, double z, int segments) {
  UvMesh m;
  m.mesh.vertices.emplace_back(0.0, 0.0, z);
  m.uv.emplace_back(0.5, 0.5);
  for (int j = 0; j <= segments; ++j) {
    const double t = longitude(j, segments);
    m.mesh.vertices.emplace_back(radius * std::cos(t), radius * std::sin(t), z);
    m.uv.emplace_back(0.5 + 0.5 * std::cos(t), 0.5 - 0.5 * std::sin(t));
  }
  for (int j = 0; j < segments; ++j)
    m.mesh.triangles.emplace_back(0, j + 1, j + 2);
  return m;
}

UvMesh sphere(double radius, int segments, int rings) {
  UvMesh m;
  for (int i = 0; i <= rings; ++i) {
    const double polar = kPi * i / rings;
    for (int j = 0; j <= segments; ++j) {
      const double t = longitude(j, segments);
      m.mesh.vertices.emplace_back(radius * std::sin(polar) * std::cos(t),
                                   radius * std::sin(polar) * std::sin(t),
                                   radius * std::cos(polar));
      m.uv.emplace_back(static_cast<double>(j) / segments, static_cast<double>(i) / rings);
    }
  }
  grid_triangles(m, 0, rings, segments);
  return m;
}

UvMesh torus_arc(double major, double minor, double from_rad, double to_rad, int segments,
                 int tube_segments) {
  UvMesh m;
  for (int a = 0; a <= segments; ++a) {
    const double alpha = from_rad + (to_rad - from_rad) * a / segments;
    const Eigen::Vector3d radial(std::cos(alpha), 0.0, std::sin(alpha));
    for (int b = 0; b <= tube_segments; ++b) {
      const double beta = 2.0 * kPi * b / tube_segments;
      m.mesh.vertices.push_back(
          major * radial +
          minor * (std::cos(beta) * radial + std::sin(beta) * Eigen::Vector3d::UnitY()));
      m.uv.emplace_back(static_cast<double>(a) / segments, static_cast<double>(b) / tube_segments);
    }
  }
  grid_triangles(m, 0, segments, tube_segments);
  return m;
}

UvMesh quad(const Eigen::Vector3d& corner, const Eigen::Vector3d& edge_u,
            const Eigen::Vector3d& edge_v) {
  UvMesh m;
  m.mesh.vertices = {corner, corner + edge_u, corner + edge_v, corner + edge_u + edge_v};
  m.uv = {{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}, {1.0, 1.0}};
  m.mesh.triangles = {{0, 2, 1}, {1, 2, 3}};
  return m;
}

void append(UvMesh& a, const UvMesh& b, const Eigen::Isometry3d& pose) {
  const int offset = static_cast<int>(a.mesh.vertices.size());
  for (const auto& v : b.mesh.vertices)
    a.mesh.vertices.push_back(pose * v);
  a.uv.insert(a.uv.end(), b.uv.begin(), b.uv.end());
  for (const auto& t : b.mesh.triangles)
    a.mesh.triangles.push_back(t + Eigen::Vector3i::Constant(offset));
}

}  // namespace easel::sim::scene_detail
