#include "easel/planning/canvas.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace easel::planning {
namespace {

// A per-pixel value in [0, 1) that depends only on the pixel and the seed (SplitMix64 finaliser).
float tooth_value(int x, int y, std::uint32_t seed) {
  std::uint64_t z = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(x)) << 32) ^
                    static_cast<std::uint32_t>(y) ^ (static_cast<std::uint64_t>(seed) << 17);
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return static_cast<float>(z >> 40) / static_cast<float>(1ULL << 24);
}

}  // namespace

void validate(const PaintModelOptions& o) {
  if (!(o.capacity_mm > 0.0))
    throw std::invalid_argument("paint model: capacity_mm must be positive");
  if (!(o.opaque_load > 0.0 && o.opaque_load <= 1.0)) {
    throw std::invalid_argument("paint model: opaque_load must be in (0, 1]");
  }
  if (!(o.stamp_spacing_px > 0.0)) {
    throw std::invalid_argument("paint model: stamp_spacing_px must be positive");
  }
}

Canvas::Canvas(cv::Size size_px, double mm_per_px, const PaintModelOptions& options)
    : options_(options), mm_per_px_(mm_per_px) {
  validate(options);
  if (size_px.width <= 0 || size_px.height <= 0) {
    throw std::invalid_argument("canvas: size must be positive");
  }
  if (!(mm_per_px > 0.0)) throw std::invalid_argument("canvas: mm_per_px must be positive");
  lab_ = cv::Mat(size_px, CV_32FC3, cv::Scalar(options.paper.L, options.paper.a, options.paper.b));
  painted_ = cv::Mat(size_px, CV_8UC1, cv::Scalar(0));
  tooth_ = cv::Mat(size_px, CV_32F);
  for (int y = 0; y < size_px.height; ++y) {
    auto* row = tooth_.ptr<float>(y);
    for (int x = 0; x < size_px.width; ++x)
      row[x] = tooth_value(x, y, options.tooth_seed);
  }
}

void Canvas::dip(int colour, const perception::Lab& lab) {
  colour_ = colour;
  paint_ = lab;
  used_mm_ = 0.0;
  loaded_ = true;
}

void Canvas::wash() {
  colour_ = -1;
  loaded_ = false;
}

double Canvas::load() const {
  if (!loaded_) return 0.0;
  return std::max(0.0, 1.0 - used_mm_ / options_.capacity_mm);
}

double Canvas::coverage_at(double load) const {
  return std::clamp(load / options_.opaque_load, 0.0, 1.0);
}

void Canvas::stamp(cv::Point2d c, double r) {
  cover(c, r, paint_, coverage());
}

void Canvas::deposit(cv::Point2d c, double r, const perception::Lab& paint, double load) {
  cover(c, r, paint, coverage_at(load));
}

void Canvas::cover(cv::Point2d c, double r, const perception::Lab& paint_lab, double fraction) {
  if (!(fraction > 0.0) || !(r > 0.0)) return;
  const int x0 = std::max(0, static_cast<int>(std::floor(c.x - r)));
  const int x1 = std::min(lab_.cols - 1, static_cast<int>(std::ceil(c.x + r)));
  const int y0 = std::max(0, static_cast<int>(std::floor(c.y - r)));
  const int y1 = std::min(lab_.rows - 1, static_cast<int>(std::ceil(c.y + r)));
  const cv::Vec3f paint(paint_lab.L, paint_lab.a, paint_lab.b);
  const auto cover_f = static_cast<float>(fraction);
  for (int y = y0; y <= y1; ++y) {
    auto* lab = lab_.ptr<cv::Vec3f>(y);
    auto* painted = painted_.ptr<unsigned char>(y);
    const auto* tooth = tooth_.ptr<float>(y);
    for (int x = x0; x <= x1; ++x) {
      const double dx = x - c.x, dy = y - c.y;
      if (dx * dx + dy * dy > r * r) continue;
      if (tooth[x] >= cover_f) continue;
      lab[x] = paint;
      painted[x] = 255;
    }
  }
}

void Canvas::paint_stroke(const std::vector<cv::Point2d>& points, double r) {
  paint_stroke(points, std::vector<double>(points.size(), r));
}

void Canvas::paint_stroke(const std::vector<cv::Point2d>& points,
                          const std::vector<double>& radii) {
  if (points.size() != radii.size()) {
    throw std::invalid_argument("canvas: paint_stroke needs one radius per point");
  }
  if (points.empty()) return;
  // Touching down deposits a footprint's worth of paint.
  stamp(points.front(), radii.front());
  used_mm_ += 2.0 * radii.front() * mm_per_px_;
  for (std::size_t i = 1; i < points.size(); ++i) {
    const cv::Point2d a = points[i - 1], b = points[i];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    const int n = std::max(1, static_cast<int>(std::ceil(len / options_.stamp_spacing_px)));
    for (int k = 1; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      used_mm_ += len / n * mm_per_px_;
      stamp(a + t * (b - a), radii[i - 1] + t * (radii[i] - radii[i - 1]));
    }
  }
}

cv::Mat Canvas::to_bgr() const {
  return perception::lab_to_bgr(lab_);
}

}  // namespace easel::planning
