#include <opencv2/core.hpp>
#include <stdexcept>

#include "easel/peers/colour_peers.hpp"

namespace easel::peers {

QuantizedImage opencv_kmeans(const cv::Mat& bgr, int k, perception::ClusteringSpace space,
                             int iterations) {
  if (k < 1 || k > 256) throw std::invalid_argument("opencv_kmeans: k must be in 1..256");
  const perception::ClusteringInput in = perception::make_clustering_input(bgr, cv::Mat(), space);
  const auto n = static_cast<int>(in.points.size());
  cv::Mat data(n, 3, CV_32F);
  for (int i = 0; i < n; ++i) {
    auto* row = data.ptr<float>(i);
    row[0] = in.points.c0[static_cast<std::size_t>(i)];
    row[1] = in.points.c1[static_cast<std::size_t>(i)];
    row[2] = in.points.c2[static_cast<std::size_t>(i)];
  }
  cv::Mat labels;
  cv::Mat centres;
  cv::theRNG().state = 0x12345678;  // the same seeding on every run
  cv::kmeans(data, k, labels, cv::TermCriteria(cv::TermCriteria::MAX_ITER, iterations, 0.0), 1,
             cv::KMEANS_PP_CENTERS, centres);
  QuantizedImage out;
  for (int m = 0; m < centres.rows; ++m) {
    const float* c = centres.ptr<float>(m);
    if (space == perception::ClusteringSpace::kLab) {
      const cv::Vec3b rgb = perception::lab_to_srgb({c[0], c[1], c[2]});
      out.palette_bgr.emplace_back(rgb[2], rgb[1], rgb[0]);
    } else {
      out.palette_bgr.emplace_back(cv::saturate_cast<uchar>(c[2]), cv::saturate_cast<uchar>(c[1]),
                                   cv::saturate_cast<uchar>(c[0]));
    }
  }
  out.labels.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    out.labels[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(labels.at<int>(i));
  return out;
}

}  // namespace easel::peers
