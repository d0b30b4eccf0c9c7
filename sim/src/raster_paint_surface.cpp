#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "easel/sim/paint_surface.hpp"

namespace easel::sim {

RasterPaintSurface::RasterPaintSurface(double width_mm, double height_mm,
                                       const RasterSurfaceOptions& options)
    : px_per_mm_(options.px_per_mm) {
  if (!(width_mm > 0.0) || !(height_mm > 0.0) || !(options.px_per_mm > 0.0)) {
    throw std::invalid_argument(
        "RasterPaintSurface: width_mm, height_mm and px_per_mm must be positive");
  }
  const int w = std::max(1, static_cast<int>(std::lround(width_mm * px_per_mm_)));
  const int h = std::max(1, static_cast<int>(std::lround(height_mm * px_per_mm_)));
  const auto& b = options.background_rgb;
  rgb_ = cv::Mat3f(
      h, w,
      cv::Vec3f(static_cast<float>(b[0]), static_cast<float>(b[1]), static_cast<float>(b[2])));
}

void RasterPaintSurface::deposit(const Dab& dab) {
  const double cx = dab.x_mm * px_per_mm_, cy = dab.y_mm * px_per_mm_,
               r = dab.radius_mm * px_per_mm_;
  const double opacity = std::clamp(dab.opacity, 0.0, 1.0);
  if (opacity <= 0.0 || r <= 0.0) return;
  const int x0 = std::max(0, static_cast<int>(std::floor(cx - r - 1))),
            x1 = std::min(rgb_.cols - 1, static_cast<int>(std::ceil(cx + r + 1)));
  const int y0 = std::max(0, static_cast<int>(std::floor(cy - r - 1))),
            y1 = std::min(rgb_.rows - 1, static_cast<int>(std::ceil(cy + r + 1)));
  const cv::Vec3f colour(static_cast<float>(dab.rgb[0]), static_cast<float>(dab.rgb[1]),
                         static_cast<float>(dab.rgb[2]));
  for (int y = y0; y <= y1; ++y) {
    cv::Vec3f* row = rgb_.ptr<cv::Vec3f>(y);
    for (int x = x0; x <= x1; ++x) {
      // Pixel centres at +0.5; a one-pixel linear ramp at the rim keeps edges from aliasing.
      const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
      const double coverage = std::clamp(r + 0.5 - d, 0.0, 1.0);
      const auto a = static_cast<float>(coverage * opacity);
      if (a > 0.0f) row[x] = row[x] * (1.0f - a) + colour * a;
    }
  }
}

cv::Mat RasterPaintSurface::image_bgr8() const {
  cv::Mat bgr;
  cv::cvtColor(rgb_, bgr, cv::COLOR_RGB2BGR);
  bgr.convertTo(bgr, CV_8UC3, 255.0);
  return bgr;
}

}  // namespace easel::sim
