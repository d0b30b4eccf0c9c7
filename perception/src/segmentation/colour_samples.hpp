#pragma once
// The nearest foreground and background colours of a pixel outside a region: the samples both the
// alpha estimator and the mixing test (mixing_band.hpp) explain a pixel's colour with.

#include <algorithm>
#include <cstddef>
#include <opencv2/core.hpp>
#include <vector>

namespace easel::perception::cifs {

/// The offsets within `radius` (the centre excluded), nearest first, ties in scan order.
[[nodiscard]] inline std::vector<cv::Point> offsets_by_distance(int radius) {
  std::vector<cv::Point> out;
  for (int dy = -radius; dy <= radius; ++dy) {
    for (int dx = -radius; dx <= radius; ++dx) {
      if ((dx != 0 || dy != 0) && dx * dx + dy * dy <= radius * radius) out.emplace_back(dx, dy);
    }
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const cv::Point& a, const cv::Point& b) { return a.dot(a) < b.dot(b); });
  return out;
}

/// Up to `samples` colours each of the foreground (mask ≠ 0) and background pixels nearest to
/// (x, y) in `offsets` order, skipping pixels where `excluded` ≠ 0.
inline void nearest_samples(const cv::Mat& image, const cv::Mat& mask, const cv::Mat& excluded,
                            cv::Point at, const std::vector<cv::Point>& offsets,
                            std::size_t samples, std::vector<cv::Vec3f>& fg,
                            std::vector<cv::Vec3f>& bg) {
  fg.clear();
  bg.clear();
  for (const cv::Point& d : offsets) {
    const cv::Point q = at + d;
    if (q.x < 0 || q.y < 0 || q.x >= image.cols || q.y >= image.rows) continue;
    if (excluded.at<std::uint8_t>(q) != 0) continue;
    auto& side = mask.at<std::uint8_t>(q) != 0 ? fg : bg;
    if (side.size() < samples) side.emplace_back(image.at<cv::Vec3b>(q));
    if (fg.size() >= samples && bg.size() >= samples) break;
  }
}

}  // namespace easel::perception::cifs
