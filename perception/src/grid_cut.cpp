#include "grid_cut.hpp"

#include <cmath>

namespace easel::perception::detail {

cv::Mat potts_weights(const cv::Mat& colour, const cv::Rect& r, double smoothness, int scale) {
  const auto each_pair = [&](auto&& f) {
    for (int y = r.y; y < r.y + r.height; ++y) {
      for (int x = r.x; x < r.x + r.width; ++x) {
        for (int k = 0; k < 4; ++k) {
          const int u = x + kDx[k], v = y + kDy[k];
          if (!r.contains(cv::Point(u, v))) {
            continue;
          }
          const cv::Vec3f d = colour.at<cv::Vec3f>(y, x) - colour.at<cv::Vec3f>(v, u);
          f(x, y, k, d.dot(d));
        }
      }
    }
  };
  double total = 0;
  double pairs = 0;
  each_pair([&](int, int, int, float d2) {
    total += d2;
    pairs += 1;
  });
  const double beta = total > 0 ? pairs / (2 * total) : 0.0;
  cv::Mat w(colour.size(), CV_32FC4, cv::Scalar::all(0));
  each_pair([&](int x, int y, int k, float d2) {
    const double distance = k < 2 ? 1.0 : std::sqrt(2.0);
    w.at<cv::Vec4f>(y, x)[k] =
        static_cast<float>(smoothness * scale * std::exp(-beta * d2) / distance);
  });
  return w;
}

}  // namespace easel::perception::detail
