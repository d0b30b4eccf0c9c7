#include "stroke_ribbon.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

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

TriangleMesh stroke_ribbon(const std::vector<planning::ToolPoint>& path_mm, double width_mm,
                           double lift_mm, double simplify_mm) {
  const std::vector<planning::ToolPoint> path = simplify_polyline(path_mm, simplify_mm);
  const double z = -lift_mm / 1000.0;
  const double half = 0.5 * width_mm;
  TriangleMesh m;
  auto vertex = [&](const Eigen::Vector2d& p_mm) {
    m.vertices.emplace_back(p_mm.x() / 1000.0, p_mm.y() / 1000.0, z);
  };
  if (path.size() == 1) {
    const Eigen::Vector2d c(path[0].x_mm, path[0].y_mm);
    vertex(c + Eigen::Vector2d(-half, -half));
    vertex(c + Eigen::Vector2d(half, -half));
    vertex(c + Eigen::Vector2d(-half, half));
    vertex(c + Eigen::Vector2d(half, half));
    m.triangles = {{0, 1, 2}, {1, 3, 2}};
    return m;
  }
  const std::size_t n = path.size();
  auto at = [&](std::size_t i) { return Eigen::Vector2d(path[i].x_mm, path[i].y_mm); };
  for (std::size_t i = 0; i < n; ++i) {
    // The direction through a corner is the mean of its two segments; at a reversal (they
    // cancel) the incoming segment's direction is used.
    const Eigen::Vector2d in = i > 0 ? (at(i) - at(i - 1)).normalized() : Eigen::Vector2d::Zero();
    const Eigen::Vector2d out =
        i + 1 < n ? (at(i + 1) - at(i)).normalized() : Eigen::Vector2d::Zero();
    Eigen::Vector2d dir = in + out;
    if (dir.norm() < 1e-6) dir = i > 0 ? in : out;
    dir.normalize();
    const Eigen::Vector2d side(-dir.y(), dir.x());
    vertex(at(i) + half * side);
    vertex(at(i) - half * side);
  }
  for (int i = 0; i + 1 < static_cast<int>(n); ++i) {
    m.triangles.emplace_back(2 * i, 2 * i + 2, 2 * i + 1);
    m.triangles.emplace_back(2 * i + 1, 2 * i + 2, 2 * i + 3);
  }
  return m;
}

}  // namespace easel::sim::detail
