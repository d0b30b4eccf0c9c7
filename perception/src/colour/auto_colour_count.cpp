// Automatic number of colours: the smallest k whose reduction keeps the 99th-percentile CIEDE2000
// error under a target.

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>

#include "easel/perception/colour_reduction.hpp"

namespace easel::perception {

double p99_delta_e2000(const cv::Mat& original_bgr, const cv::Mat& reduced_bgr,
                       const cv::Mat& mask) {
  if (original_bgr.empty() || original_bgr.type() != CV_8UC3 ||
      reduced_bgr.size() != original_bgr.size() || reduced_bgr.type() != CV_8UC3) {
    throw std::invalid_argument("p99_delta_e2000: needs two 8-bit BGR images of the same size");
  }
  if (!mask.empty() && (mask.size() != original_bgr.size() || mask.type() != CV_8UC1)) {
    throw std::invalid_argument("p99_delta_e2000: mask must be 8-bit single-channel, image-sized");
  }
  const cv::Mat a = bgr_to_lab(original_bgr);
  const cv::Mat b = bgr_to_lab(reduced_bgr);
  std::vector<double> errors;
  errors.reserve(original_bgr.total());
  for (int y = 0; y < a.rows; ++y) {
    const auto* ra = a.ptr<cv::Vec3f>(y);
    const auto* rb = b.ptr<cv::Vec3f>(y);
    const std::uint8_t* m = mask.empty() ? nullptr : mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < a.cols; ++x) {
      if (m != nullptr && m[x] == 0) continue;
      errors.push_back(delta_e2000({ra[x][0], ra[x][1], ra[x][2]}, {rb[x][0], rb[x][1], rb[x][2]}));
    }
  }
  if (errors.empty()) throw std::invalid_argument("p99_delta_e2000: the mask selects no pixel");
  const auto rank = static_cast<std::ptrdiff_t>(0.99 * static_cast<double>(errors.size() - 1));
  std::nth_element(errors.begin(), errors.begin() + rank, errors.end());
  return errors[static_cast<std::size_t>(rank)];
}

AutoColourCount reduce_colours_auto(const cv::Mat& bgr, const cv::Mat& mask,
                                    const ColourReductionOptions& options,
                                    const AutoColourCountOptions& auto_options) {
  const int limit = mask.empty() ? 256 : 255;
  if (auto_options.min_k < 1 || auto_options.max_k > limit ||
      auto_options.min_k > auto_options.max_k) {
    throw std::invalid_argument(
        "automatic colour count: need 1 <= min_k <= max_k <= " + std::to_string(limit) +
        " (got min_k " + std::to_string(auto_options.min_k) + ", max_k " +
        std::to_string(auto_options.max_k) + ")");
  }
  if (!(auto_options.target_p99_delta_e2000 > 0.0)) {
    throw std::invalid_argument("automatic colour count: target_p99_delta_e2000 must be > 0");
  }
  std::map<int, AutoColourCount> tried;
  auto attempt = [&](int k) -> const AutoColourCount& {
    auto it = tried.find(k);
    if (it != tried.end()) return it->second;
    ColourReductionOptions o = options;
    o.k = k;
    AutoColourCount a;
    a.k = k;
    a.reduction = reduce_colours(bgr, mask, o);
    a.p99_delta_e2000 = p99_delta_e2000(bgr, a.reduction.reduced, mask);
    a.met_target = a.p99_delta_e2000 < auto_options.target_p99_delta_e2000;
    return tried.emplace(k, std::move(a)).first->second;
  };
  // Doubling bracket: the first k (min_k, 2·min_k, ...) that meets the target.
  int low = auto_options.min_k - 1;  // largest k known to fail (min_k − 1 = none tried)
  int high = auto_options.min_k;
  while (!attempt(high).met_target) {
    if (high == auto_options.max_k) return attempt(high);  // nothing met the target
    low = high;
    high = std::min(auto_options.max_k, high * 2);
  }
  // Bisection between the last failing and the first passing k.
  while (high - low > 1) {
    const int mid = low + (high - low) / 2;
    if (attempt(mid).met_target) {
      high = mid;
    } else {
      low = mid;
    }
  }
  return attempt(high);
}

}  // namespace easel::perception
