#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "easel/peers/segmentation_peers.hpp"

namespace easel::peers {

cv::Mat grabcut_segment(const cv::Mat& bgr, const cv::Mat& trimap, const GrabCutOptions& options) {
  if (bgr.type() != CV_8UC3 || trimap.type() != CV_8UC1 || bgr.size() != trimap.size()) {
    throw std::invalid_argument("grabcut_segment: needs 8-bit BGR and a same-sized 8-bit trimap");
  }
  cv::Mat gc(trimap.size(), CV_8UC1);
  for (int y = 0; y < trimap.rows; ++y) {
    for (int x = 0; x < trimap.cols; ++x) {
      const auto t = trimap.at<std::uint8_t>(y, x);
      gc.at<std::uint8_t>(y, x) = t == 255 ? cv::GC_FGD : t == 0 ? cv::GC_BGD : cv::GC_PR_FGD;
    }
  }
  cv::Mat bgd_model, fgd_model;
  cv::grabCut(bgr, gc, cv::Rect(), bgd_model, fgd_model, options.iterations, cv::GC_INIT_WITH_MASK);
  cv::Mat out = (gc & 1) * 255;
  return out;
}

}  // namespace easel::peers
