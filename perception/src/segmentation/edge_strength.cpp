#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "segmentation/workspace.hpp"

namespace easel::perception::cifs {

std::vector<float> edge_strength(const cv::Mat& lab, double sigma) {
  cv::Mat smooth;
  if (sigma > 0) {
    cv::GaussianBlur(lab, smooth, cv::Size(), sigma, sigma, cv::BORDER_REPLICATE);
  } else {
    smooth = lab;
  }
  cv::Mat dx, dy;
  cv::Sobel(smooth, dx, CV_32F, 1, 0, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
  cv::Sobel(smooth, dy, CV_32F, 0, 1, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
  const int n = lab.rows * lab.cols;
  std::vector<float> e(static_cast<std::size_t>(n));
  for (int y = 0; y < lab.rows; ++y) {
    const auto* gx = dx.ptr<cv::Vec3f>(y);
    const auto* gy = dy.ptr<cv::Vec3f>(y);
    for (int x = 0; x < lab.cols; ++x) {
      float m = 0.F;
      for (int c = 0; c < 3; ++c)
        m = std::max(m, gx[x][c] * gx[x][c] + gy[x][c] * gy[x][c]);
      e[static_cast<std::size_t>(y * lab.cols + x)] = std::sqrt(m);
    }
  }
  // Normalising by a high percentile rather than the maximum keeps one specular glint from making
  // every other edge look weak.
  std::vector<float> sample;
  const int step = n > 40000 ? 4 : 1;
  sample.reserve(static_cast<std::size_t>(n / step + 1));
  for (int i = 0; i < n; i += step)
    sample.push_back(e[static_cast<std::size_t>(i)]);
  const auto k = static_cast<std::ptrdiff_t>(0.99 * static_cast<double>(sample.size() - 1));
  std::nth_element(sample.begin(), sample.begin() + k, sample.end());
  const float p99 = std::max(sample[static_cast<std::size_t>(k)], 1e-6F);
  for (float& v : e)
    v = std::min(1.F, v / p99);
  return e;
}

}  // namespace easel::perception::cifs
