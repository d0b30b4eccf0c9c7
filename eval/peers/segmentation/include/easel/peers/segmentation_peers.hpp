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

/// cv::grabCut in rect mode (GC_INIT_WITH_RECT): outside `box` background, inside probable
/// foreground, the published box protocol of GrabCut (Rother et al. 2004). Returns a 0/255 mask.
[[nodiscard]] cv::Mat grabcut_box(const cv::Mat& bgr, const cv::Rect& box,
                                  const GrabCutOptions& options = {});

/// cv::grabCut from scribbles (trimap values: 255 / 0 marked, 128 unmarked): marked pixels are
/// hard constraints; an unmarked pixel starts as probable foreground when it is nearer a
/// foreground scribble than a background one, else probable background. Returns a 0/255 mask.
[[nodiscard]] cv::Mat grabcut_scribbles(const cv::Mat& bgr, const cv::Mat& scribbles,
                                        const GrabCutOptions& options = {});

/// OpenCV contrib's information-flow matting (cv::alphamat::infoFlow). Returns alpha, CV_8UC1.
[[nodiscard]] cv::Mat alphamat_alpha(const cv::Mat& bgr, const cv::Mat& trimap);

}  // namespace easel::peers
