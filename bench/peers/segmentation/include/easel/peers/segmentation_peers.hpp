#pragma once
// Wrappers of the segmentation and matting peers, taking the pipeline's trimap convention
// (0 sure background, 128 unknown, 255 sure foreground).

#include <opencv2/core.hpp>

namespace easel::peers {

struct GrabCutOptions {
  int iterations = 5;  ///< the baseline protocol of ALGORITHMS.md §4.4
};

/// cv::grabCut in mask mode: sure pixels are hard constraints, unknown pixels start as probable
/// foreground (so no ground truth leaks into the initialisation). Returns a 0/255 mask.
[[nodiscard]] cv::Mat grabcut_segment(const cv::Mat& bgr, const cv::Mat& trimap,
                                      const GrabCutOptions& options = {});

/// OpenCV contrib's information-flow matting (cv::alphamat::infoFlow). Returns alpha, CV_8UC1.
[[nodiscard]] cv::Mat alphamat_alpha(const cv::Mat& bgr, const cv::Mat& trimap);

}  // namespace easel::peers
