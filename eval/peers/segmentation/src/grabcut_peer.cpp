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

cv::Mat grabcut_box(const cv::Mat& bgr, const cv::Rect& box, const GrabCutOptions& options) {
  if (bgr.type() != CV_8UC3) throw std::invalid_argument("grabcut_box: needs 8-bit BGR");
  cv::Mat gc(bgr.size(), CV_8UC1, cv::Scalar(cv::GC_BGD));
  cv::Mat bgd_model, fgd_model;
  cv::grabCut(bgr, gc, box & cv::Rect(cv::Point(), bgr.size()), bgd_model, fgd_model,
              options.iterations, cv::GC_INIT_WITH_RECT);
  cv::Mat out = (gc & 1) * 255;
  return out;
}

cv::Mat grabcut_scribbles(const cv::Mat& bgr, const cv::Mat& scribbles,
                          const GrabCutOptions& options) {
  if (bgr.type() != CV_8UC3 || scribbles.type() != CV_8UC1 || bgr.size() != scribbles.size()) {
    throw std::invalid_argument("grabcut_scribbles: needs 8-bit BGR and same-sized scribbles");
  }
  cv::Mat to_fg, to_bg;
  cv::distanceTransform(scribbles != 255, to_fg, cv::DIST_L2, 3);
  cv::distanceTransform(scribbles != 0, to_bg, cv::DIST_L2, 3);
  cv::Mat gc(bgr.size(), CV_8UC1, cv::Scalar(cv::GC_PR_BGD));
  gc.setTo(cv::GC_PR_FGD, to_fg < to_bg);
  gc.setTo(cv::GC_FGD, scribbles == 255);
  gc.setTo(cv::GC_BGD, scribbles == 0);
  cv::Mat bgd_model, fgd_model;
  cv::grabCut(bgr, gc, cv::Rect(), bgd_model, fgd_model, options.iterations, cv::GC_INIT_WITH_MASK);
  cv::Mat out = (gc & 1) * 255;
  return out;
}

}  // namespace easel::peers
