#include "stroke_ribbon.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <utility>

namespace easel::sim::detail {
namespace {

double distance_to_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                           const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double u = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + u * ab - p).norm();
}

void douglas_peucker(const std::vector<Eigen::Vector2d>& pts, std::size_t first, std::size_t last,
                     double tolerance, std::vector<bool>& keep) {
  // Iterative, so a path of thousands of points cannot exhaust the stack.
  std::vector<std::pair<std::size_t, std::size_t>> todo{{first, last}};
  while (!todo.empty()) {
    const auto [a, b] = todo.back();
    todo.pop_back();
    double worst = -1.0;
    std::size_t at = a;
    for (std::size_t i = a + 1; i < b; ++i) {
      const double d = distance_to_segment(pts[i], pts[a], pts[b]);
      if (d > worst) {
        worst = d;
        at = i;
      }
    }
    if (worst > tolerance) {
      keep[at] = true;
      todo.emplace_back(a, at);
      todo.emplace_back(at, b);
    }
  }
}

}  // namespace

std::vector<planning::ToolPoint> simplify_polyline(const std::vector<planning::ToolPoint>& path,
                                                   double tolerance_mm) {
  std::vector<planning::ToolPoint> unique;
  for (const auto& p : path) {
    if (unique.empty() ||
        std::hypot(p.x_mm - unique.back().x_mm, p.y_mm - unique.back().y_mm) > 1e-9)
      unique.push_back(p);
  }
  if (unique.size() <= 2) return unique;
  std::vector<Eigen::Vector2d> pts;
  for (const auto& p : unique)
    pts.emplace_back(p.x_mm, p.y_mm);
  std::vector<bool> keep(pts.size(), false);
  keep.front() = keep.back() = true;
  douglas_peucker(pts, 0, pts.size() - 1, tolerance_mm, keep);
  std::vector<planning::ToolPoint> out;
  for (std::size_t i = 0; i < unique.size(); ++i)
    if (keep[i]) out.push_back(unique[i]);
  return out;
}

namespace {

constexpr int kHalfCircleSegments = 8;

// Points closer than `min_step_mm` to the last kept one say nothing about the stroke's shape (a
// dab's dwell, the physics step's jitter) and would make slivers; the last point is kept as the
// end, replacing a kept neighbour that is too close.
std::vector<planning::ToolPoint> drop_close_points(const std::vector<planning::ToolPoint>& path,
                                                   double min_step_mm) {
  std::vector<planning::ToolPoint> out;
  for (const auto& p : path) {
    if (out.empty() ||
        std::hypot(p.x_mm - out.back().x_mm, p.y_mm - out.back().y_mm) >= min_step_mm)
      out.push_back(p);
  }
  if (out.size() >= 2 &&
      std::hypot(path.back().x_mm - out.back().x_mm, path.back().y_mm - out.back().y_mm) > 0.0) {
    out.back() = path.back();
  }
  if (out.size() == 2 &&
      std::hypot(out[1].x_mm - out[0].x_mm, out[1].y_mm - out[0].y_mm) < min_step_mm)
    out.pop_back();
  return out;
}

class MeshBuilder {
 public:
  // A triangle below a billionth of the width squared is a sliver (collinear points): no replay
  // shows it, and glTF viewers count it as an empty primitive.
  MeshBuilder(double lift_mm, double width_mm)
      : z_(-lift_mm / 1000.0), min_area_m2_(1e-9 * (width_mm / 1000.0) * (width_mm / 1000.0)) {}
  int vertex(const Eigen::Vector2d& p_mm) {
    mesh_.vertices.emplace_back(p_mm.x() / 1000.0, p_mm.y() / 1000.0, z_);
    return static_cast<int>(mesh_.vertices.size()) - 1;
  }
  void triangle(int a, int b, int c) {
    const Eigen::Vector3d& pa = mesh_.vertices[static_cast<std::size_t>(a)];
    const Eigen::Vector3d ab = mesh_.vertices[static_cast<std::size_t>(b)] - pa;
    const Eigen::Vector3d ac = mesh_.vertices[static_cast<std::size_t>(c)] - pa;
    if (0.5 * ab.cross(ac).norm() > min_area_m2_) mesh_.triangles.emplace_back(a, b, c);
  }
  // A fan of `segments` triangles around `centre` from angle a0 to a1 (radians, counter-clockwise),
  // with the area of the circular sector: the polygon's radius is raised by sqrt(θ / sin θ).
  void fan(const Eigen::Vector2d& centre, double radius, double a0, double a1, int segments) {
    const double step = (a1 - a0) / segments;
    radius *= std::sqrt(step / std::sin(step));
    const int c = vertex(centre);
    int previous = vertex(centre + radius * Eigen::Vector2d(std::cos(a0), std::sin(a0)));
    for (int k = 1; k <= segments; ++k) {
      const double a = a0 + (a1 - a0) * k / segments;
      const int next = vertex(centre + radius * Eigen::Vector2d(std::cos(a), std::sin(a)));
      triangle(c, previous, next);
      previous = next;
    }
  }
  TriangleMesh take() { return std::move(mesh_); }

 private:
  double z_;
  double min_area_m2_;
  TriangleMesh mesh_;
};

}  // namespace

TriangleMesh stroke_ribbon(const std::vector<planning::ToolPoint>& path_mm, double width_mm,
                           double lift_mm, double simplify_mm) {
  const double half = 0.5 * width_mm;
  const std::vector<planning::ToolPoint> path =
      drop_close_points(simplify_polyline(path_mm, simplify_mm), std::max(simplify_mm, 1e-3));
  MeshBuilder m(lift_mm, width_mm);
  auto at = [&](std::size_t i) { return Eigen::Vector2d(path[i].x_mm, path[i].y_mm); };
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < path.size(); ++i)
    centre += at(i) / static_cast<double>(path.size());
  double extent = 0.0;
  for (std::size_t i = 0; i < path.size(); ++i)
    extent = std::max(extent, (at(i) - centre).norm());
  if (extent <= kDabExtent * width_mm) {
    // A dab (the brush pressed and lifted in place): the disc the paint model lays.
    m.fan(centre, half + extent, 0.0, 2.0 * M_PI, 2 * kHalfCircleSegments);
    return m.take();
  }
  const std::size_t n = path.size();
  std::vector<int> left(n), right(n);
  std::vector<Eigen::Vector2d> dirs(n);
  for (std::size_t i = 0; i < n; ++i) {
    // The direction through a corner is the mean of its two segments; at a reversal (they
    // cancel) the incoming segment's direction is used.
    const Eigen::Vector2d in = i > 0 ? (at(i) - at(i - 1)).normalized() : Eigen::Vector2d::Zero();
    const Eigen::Vector2d out =
        i + 1 < n ? (at(i + 1) - at(i)).normalized() : Eigen::Vector2d::Zero();
    Eigen::Vector2d dir = in + out;
    if (dir.norm() < 1e-6) dir = i > 0 ? in : out;
    dirs[i] = dir.normalized();
    const Eigen::Vector2d side(-dirs[i].y(), dirs[i].x());
    left[i] = m.vertex(at(i) + half * side);
    right[i] = m.vertex(at(i) - half * side);
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    m.triangle(left[i], left[i + 1], right[i]);
    m.triangle(right[i], left[i + 1], right[i + 1]);
  }
  // Round caps: the paint model's first and last discs reach half a width past the ends.
  const double start = std::atan2(dirs.front().y(), dirs.front().x());
  const double end = std::atan2(dirs.back().y(), dirs.back().x());
  m.fan(at(0), half, start + M_PI / 2.0, start + 3.0 * M_PI / 2.0, kHalfCircleSegments);
  m.fan(at(n - 1), half, end - M_PI / 2.0, end + M_PI / 2.0, kHalfCircleSegments);
  return m.take();
}

}  // namespace easel::sim::detail
