// alphamat.hpp does not include the core header it needs.
#include <opencv2/core.hpp>
// clang-format off
#include <opencv2/alphamat.hpp>
// clang-format on
#include <stdexcept>

#include "easel/peers/segmentation_peers.hpp"

namespace easel::peers {

cv::Mat alphamat_alpha(const cv::Mat& bgr, const cv::Mat& trimap) {
  if (bgr.type() != CV_8UC3 || trimap.type() != CV_8UC1 || bgr.size() != trimap.size()) {
    throw std::invalid_argument("alphamat_alpha: needs 8-bit BGR and a same-sized 8-bit trimap");
  }
  cv::Mat alpha;
  cv::alphamat::infoFlow(bgr, trimap, alpha);
  // infoFlow returns 8-bit alpha in 4.6; a float result would be in [0, 1].
  if (alpha.depth() == CV_32F || alpha.depth() == CV_64F)
    alpha.convertTo(alpha, CV_8UC1, 255.0);
  else if (alpha.type() != CV_8UC1)
    alpha.convertTo(alpha, CV_8UC1);
  return alpha;
}

}  // namespace easel::peers
