#include "easel/perception/stereo_metrics.hpp"

#include <cmath>
#include <stdexcept>

namespace easel::perception {

BadPixelRates bad_pixel_rates(const DisparityMap& map, const cv::Mat& truth, double scale,
                              int border) {
  if (map.empty()) throw std::invalid_argument("disparity: map is empty");
  if (truth.empty() || truth.channels() != 1) {
    throw std::invalid_argument("truth: expected a one-channel ground-truth disparity image");
  }
  if (truth.size() != map.disparity.size()) {
    throw std::invalid_argument("truth: size differs from the disparity map's");
  }
  if (!(scale > 0.0)) throw std::invalid_argument("scale: must be > 0");
  if (border < 0) throw std::invalid_argument("border: must be >= 0");
  cv::Mat gt;
  truth.convertTo(gt, CV_64F, 1.0 / scale);
  long counted = 0, bad1 = 0, bad2 = 0, invalid = 0;
  for (int y = border; y < gt.rows - border; ++y) {
    for (int x = border; x < gt.cols - border; ++x) {
      const double t = gt.at<double>(y, x);
      if (t <= 0.0) continue;
      ++counted;
      if (map.valid.at<unsigned char>(y, x) == 0) {
        ++invalid;
        ++bad1;
        ++bad2;
        continue;
      }
      const double err = std::abs(map.disparity.at<float>(y, x) - t);
      bad1 += err > 1.0 ? 1 : 0;
      bad2 += err > 2.0 ? 1 : 0;
    }
  }
  BadPixelRates r;
  r.scored = counted;
  if (counted > 0) {
    const double n = static_cast<double>(counted);
    r.bad1 = 100.0 * static_cast<double>(bad1) / n;
    r.bad2 = 100.0 * static_cast<double>(bad2) / n;
    r.invalid = 100.0 * static_cast<double>(invalid) / n;
  }
  return r;
}

}  // namespace easel::perception
