#include "stroke_ribbon.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <utility>

namespace easel::sim::detail {
namespace {

double distance_to_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                           const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double u = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + u * ab - p).norm();
}

double distance(const Footprint& a, const Footprint& b) {
  return std::hypot(a.x_mm - b.x_mm, a.y_mm - b.y_mm);
}

void douglas_peucker(const std::vector<Eigen::Vector3d>& pts, std::size_t first, std::size_t last,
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

std::vector<Footprint> simplify_footprints(const std::vector<Footprint>& path,
                                           double tolerance_mm) {
  std::vector<Footprint> unique;
  for (const auto& p : path) {
    if (unique.empty() || distance(p, unique.back()) > 1e-9 ||
        std::abs(p.radius_mm - unique.back().radius_mm) > 1e-9) {
      unique.push_back(p);
    }
  }
  if (unique.size() <= 2) {
    return unique;
  }
  // (x, y, radius): a footprint that grows or shrinks is kept like a corner.
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(unique.size());
  for (const auto& p : unique) {
    pts.emplace_back(p.x_mm, p.y_mm, p.radius_mm);
  }
  std::vector<bool> keep(pts.size(), false);
  keep.front() = keep.back() = true;
  douglas_peucker(pts, 0, pts.size() - 1, tolerance_mm, keep);
  std::vector<Footprint> out;
  for (std::size_t i = 0; i < unique.size(); ++i) {
    if (keep[i]) {
      out.push_back(unique[i]);
    }
  }
  return out;
}

namespace {

constexpr int kHalfCircleSegments = 8;

// Footprints closer than `min_step_mm` to the last kept one say nothing about the stroke's shape
// (a dab's dwell, the physics step's jitter) and would make slivers; of a close group the largest
// footprint stands for it, and the path's last point stays its end.
std::vector<Footprint> drop_close_points(const std::vector<Footprint>& path, double min_step_mm) {
  std::vector<Footprint> out;
  for (const auto& p : path) {
    if (out.empty() || distance(p, out.back()) >= min_step_mm) {
      out.push_back(p);
    } else {
      out.back().radius_mm = std::max(out.back().radius_mm, p.radius_mm);
    }
  }
  if (out.size() >= 2 && distance(path.back(), out.back()) > 0.0) {
    out.back().x_mm = path.back().x_mm;
    out.back().y_mm = path.back().y_mm;
  }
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
    if (0.5 * ab.cross(ac).norm() > min_area_m2_) {
      mesh_.triangles.emplace_back(a, b, c);
    }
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

TriangleMesh stroke_mesh(const std::vector<Footprint>& footprints, double lift_mm,
                         double simplify_mm) {
  const std::vector<Footprint> path =
      drop_close_points(simplify_footprints(footprints, simplify_mm), std::max(simplify_mm, 1e-3));
  double widest = 0.0;
  for (const auto& p : path) {
    widest = std::max(widest, 2.0 * p.radius_mm);
  }
  MeshBuilder m(lift_mm, widest);
  auto at = [&](std::size_t i) { return Eigen::Vector2d(path[i].x_mm, path[i].y_mm); };
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < path.size(); ++i) {
    centre += at(i) / static_cast<double>(path.size());
  }
  double extent = 0.0;
  for (std::size_t i = 0; i < path.size(); ++i) {
    extent = std::max(extent, (at(i) - centre).norm());
  }
  if (extent <= kDabExtent * widest) {
    // A dab (the brush pressed and lifted in place): the disc the paint model lays.
    m.fan(centre, 0.5 * widest + extent, 0.0, 2.0 * M_PI, 2 * kHalfCircleSegments);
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
    if (dir.norm() < 1e-6) {
      dir = i > 0 ? in : out;
    }
    dirs[i] = dir.normalized();
    const Eigen::Vector2d side(-dirs[i].y(), dirs[i].x());
    left[i] = m.vertex(at(i) + path[i].radius_mm * side);
    right[i] = m.vertex(at(i) - path[i].radius_mm * side);
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    m.triangle(left[i], left[i + 1], right[i]);
    m.triangle(right[i], left[i + 1], right[i + 1]);
  }
  // Round caps: the paint model's first and last discs reach past the ends.
  const double start = std::atan2(dirs.front().y(), dirs.front().x());
  const double end = std::atan2(dirs.back().y(), dirs.back().x());
  m.fan(at(0), path.front().radius_mm, start + M_PI / 2.0, start + 3.0 * M_PI / 2.0,
        kHalfCircleSegments);
  m.fan(at(n - 1), path.back().radius_mm, end - M_PI / 2.0, end + M_PI / 2.0, kHalfCircleSegments);
  return m.take();
}

TriangleMesh stroke_ribbon(const std::vector<planning::ToolPoint>& path_mm, double width_mm,
                           double lift_mm, double simplify_mm) {
  std::vector<Footprint> footprints;
  footprints.reserve(path_mm.size());
  for (const auto& p : path_mm) {
    footprints.push_back({p.x_mm, p.y_mm, 0.5 * width_mm});
  }
  return stroke_mesh(footprints, lift_mm, simplify_mm);
}

std::vector<planning::ToolPoint> simplify_polyline(const std::vector<planning::ToolPoint>& path,
                                                   double tolerance_mm) {
  std::vector<Footprint> footprints;
  footprints.reserve(path.size());
  for (const auto& p : path) {
    footprints.push_back({p.x_mm, p.y_mm, 0.0});
  }
  std::vector<planning::ToolPoint> out;
  for (const auto& f : simplify_footprints(footprints, tolerance_mm)) {
    out.push_back({f.x_mm, f.y_mm, 0.0});
  }
  return out;
}

}  // namespace easel::sim::detail
