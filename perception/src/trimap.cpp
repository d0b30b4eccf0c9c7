#include "easel/perception/trimap.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "image_checks.hpp"

namespace easel::perception {
namespace {

int resolve(int count, double fraction, const cv::Size& size) {
  if (count >= 0) return count;
  const double n = std::round(fraction * std::min(size.width, size.height));
  return std::max(1, static_cast<int>(n));
}

}  // namespace

void validate(const TrimapOptions& o) {
  auto fail = [](const std::string& field, const std::string& what) {
    throw std::invalid_argument("trimap option '" + field + "' must be " + what);
  };
  if (o.erosions > 1000) fail("erosions", "at most 1000 (negative = scaled to the image)");
  if (o.dilations > 1000) fail("dilations", "at most 1000 (negative = scaled to the image)");
  if (!(o.erosion_fraction > 0.0 && o.erosion_fraction < 0.5))
    fail("erosion_fraction", "in (0, 0.5)");
  if (!(o.dilation_fraction > 0.0 && o.dilation_fraction < 0.5)) {
    fail("dilation_fraction", "in (0, 0.5)");
  }
}

int resolved_erosions(const TrimapOptions& options, const cv::Size& size) {
  return resolve(options.erosions, options.erosion_fraction, size);
}

int resolved_dilations(const TrimapOptions& options, const cv::Size& size) {
  return resolve(options.dilations, options.dilation_fraction, size);
}

double Trimap::share(unsigned char label) const {
  if (labels.empty()) return 0.0;
  return static_cast<double>(cv::countNonZero(labels == label)) /
         static_cast<double>(labels.total());
}

Trimap make_trimap(const cv::Mat& rough_mask, const TrimapOptions& options) {
  validate(options);
  detail::require_mask(rough_mask, "rough_mask");
  const cv::Mat foreground = rough_mask > 0;
  if (cv::countNonZero(foreground) == 0) {
    throw std::invalid_argument("rough_mask: has no foreground pixel; there is nothing to mark");
  }
  Trimap trimap;
  trimap.erosions = resolved_erosions(options, rough_mask.size());
  trimap.dilations = resolved_dilations(options, rough_mask.size());
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  cv::Mat sure_foreground;
  cv::Mat grown;
  // Pixels beyond the image edge count as background for the erosion (an object cut by the edge
  // keeps its unknown band there) and as background for the dilation.
  cv::erode(foreground, sure_foreground, kernel, {-1, -1}, trimap.erosions, cv::BORDER_CONSTANT,
            cv::Scalar(0));
  cv::dilate(foreground, grown, kernel, {-1, -1}, trimap.dilations, cv::BORDER_CONSTANT,
             cv::Scalar(0));
  if (cv::countNonZero(sure_foreground) == 0) {
    throw std::invalid_argument(
        "rough_mask: " + std::to_string(trimap.erosions) +
        " erosions leave no sure foreground (the mask is too thin for the " +
        detail::size_text(rough_mask.size()) + " image); lower 'erosions'");
  }
  trimap.labels = cv::Mat(rough_mask.size(), CV_8U, cv::Scalar(kTrimapBackground));
  trimap.labels.setTo(kTrimapUnknown, grown);
  trimap.labels.setTo(kTrimapForeground, sure_foreground);
  return trimap;
}

}  // namespace easel::perception
