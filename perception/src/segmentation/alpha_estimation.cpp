// Colour-line alpha: a mixed pixel I lies near the segment between a foreground colour F and a
// background colour B; among nearby samples the pair whose segment passes closest to I explains it
// best, and the projection of I onto that segment is alpha (Wang & Cohen's sampling idea,
// simplified).

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "easel/perception/segmentation.hpp"
#include "segmentation/colour_samples.hpp"

namespace easel::perception {
namespace {

// Both functions take an image, an image-sized 8-bit map (the cut or an alpha) and the band.
void require_matting_inputs(const std::string& function, const cv::Mat& image,
                            const std::string& map_name, const cv::Mat& map, const cv::Mat& band) {
  if (image.empty() || image.type() != CV_8UC3) {
    throw std::invalid_argument(function + ": image must be a non-empty 8-bit 3-channel image");
  }
  const auto require_map = [&](const std::string& name, const cv::Mat& m) {
    if (m.type() != CV_8UC1 || m.size() != image.size()) {
      throw std::invalid_argument(function + ": " + name +
                                  " must be 8-bit single-channel, image-sized");
    }
  };
  require_map(map_name, map);
  require_map("band", band);
}

}  // namespace

cv::Mat estimate_alpha(const cv::Mat& image, const cv::Mat& mask, const cv::Mat& band, int samples,
                       int search_radius) {
  require_matting_inputs("estimate_alpha", image, "mask", mask, band);
  if (samples < 1) throw std::invalid_argument("estimate_alpha: samples must be at least 1");
  if (search_radius < 1)
    throw std::invalid_argument("estimate_alpha: search_radius must be at least 1");

  const std::vector<cv::Point> offsets = cifs::offsets_by_distance(search_radius);
  cv::Mat alpha = mask.clone();
  std::vector<cv::Vec3f> fg, bg;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      if (band.at<std::uint8_t>(y, x) == 0) continue;
      cifs::nearest_samples(image, mask, band, {x, y}, offsets, static_cast<std::size_t>(samples),
                            fg, bg);
      if (fg.empty() || bg.empty()) continue;  // nothing to mix: keep the hard label
      const cv::Vec3f c(image.at<cv::Vec3b>(y, x));
      float best_residual = std::numeric_limits<float>::infinity();
      float best_alpha = mask.at<std::uint8_t>(y, x) != 0 ? 1.F : 0.F;
      for (const cv::Vec3f& f : fg) {
        for (const cv::Vec3f& b : bg) {
          const cv::Vec3f fb = f - b;
          const float len2 = fb.dot(fb);
          if (len2 < 1.F) continue;  // the same colour on both sides says nothing about alpha
          const float a = std::clamp((c - b).dot(fb) / len2, 0.F, 1.F);
          const cv::Vec3f r = c - (a * f + (1.F - a) * b);
          const float residual = r.dot(r);
          if (residual < best_residual) {
            best_residual = residual;
            best_alpha = a;
          }
        }
      }
      alpha.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(best_alpha * 255.F);
    }
  }
  return alpha;
}

cv::Mat refine_alpha(const cv::Mat& image, const cv::Mat& alpha, const cv::Mat& band, int radius,
                     double eps) {
  require_matting_inputs("refine_alpha", image, "alpha", alpha, band);
  if (radius < 0 || radius > 50) {
    throw std::invalid_argument("refine_alpha: radius must be in [0, 50]");
  }
  if (!(eps > 0)) throw std::invalid_argument("refine_alpha: eps must be positive");
  cv::Mat out = alpha.clone();
  if (radius == 0 || cv::countNonZero(band) == 0) return out;
  // Only the band's bounding box is filtered, widened by what its output depends on: the window's
  // mean of the per-window coefficients, themselves window means (2·radius).
  const int reach = 2 * radius;
  const cv::Rect roi =
      (cv::boundingRect(band) + cv::Size(2 * reach, 2 * reach) - cv::Point(reach, reach)) &
      cv::Rect(0, 0, image.cols, image.rows);
  cv::Mat guide, p;
  cv::cvtColor(image(roi), guide, cv::COLOR_BGR2GRAY);
  guide.convertTo(guide, CV_32F, 1.0 / 255.0);
  alpha(roi).convertTo(p, CV_32F, 1.0 / 255.0);
  const cv::Size window(2 * radius + 1, 2 * radius + 1);
  const auto mean = [&](const cv::Mat& m) {
    cv::Mat o;
    cv::boxFilter(m, o, CV_32F, window, cv::Point(-1, -1), true, cv::BORDER_REPLICATE);
    return o;
  };
  const cv::Mat mean_i = mean(guide);
  const cv::Mat mean_p = mean(p);
  const cv::Mat cov_ip = mean(guide.mul(p)) - mean_i.mul(mean_p);
  const cv::Mat var_i = mean(guide.mul(guide)) - mean_i.mul(mean_i);
  const cv::Mat a = cov_ip / (var_i + eps);
  const cv::Mat b = mean_p - a.mul(mean_i);
  const cv::Mat q = mean(a).mul(guide) + mean(b);
  cv::Mat q8;
  q.convertTo(q8, CV_8U, 255.0);
  q8.copyTo(out(roi), band(roi));
  return out;
}

}  // namespace easel::perception
