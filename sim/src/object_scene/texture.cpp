#include "texture.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace easel::sim::scene_detail {

cv::Mat value_noise(cv::Size size, double cells_x, double cells_y, int octaves,
                    std::uint32_t seed) {
  cv::Mat sum = cv::Mat::zeros(size, CV_32F);
  double weight = 1.0;
  double total = 0.0;
  for (int o = 0; o < octaves; ++o) {
    const double scale = std::ldexp(1.0, o);
    const int gw = std::max(2, static_cast<int>(std::ceil(cells_x * scale)) + 1);
    const int gh = std::max(2, static_cast<int>(std::ceil(cells_y * scale)) + 1);
    cv::Mat grid(gh, gw, CV_32F);
    cv::RNG rng(0x9E3779B97F4A7C15ULL ^ (static_cast<std::uint64_t>(seed) * 1000003ULL + o));
    rng.fill(grid, cv::RNG::UNIFORM, 0.0, 1.0);
    cv::Mat up;
    cv::resize(grid, up, size, 0, 0, cv::INTER_CUBIC);
    cv::scaleAdd(up, weight, sum, sum);
    total += weight;
    weight *= 0.5;
  }
  sum /= total;
  // Averaging octaves narrows the spread around 0.5; stretch it back so 0..1 is used.
  sum = (sum - 0.5) * 2.2 + 0.5;
  cv::min(cv::max(sum, 0.0), 1.0, sum);
  return sum;
}

cv::Mat paint(cv::Size size, const std::function<Eigen::Vector3d(int x, int y)>& rgb) {
  cv::Mat out(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y) {
    auto* row = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < size.width; ++x) {
      const Eigen::Vector3d c = rgb(x, y).cwiseMax(0.0).cwiseMin(1.0) * 255.0;
      row[x] = cv::Vec3b(static_cast<unsigned char>(std::lround(c[2])),
                         static_cast<unsigned char>(std::lround(c[1])),
                         static_cast<unsigned char>(std::lround(c[0])));
    }
  }
  return out;
}

}  // namespace easel::sim::scene_detail
