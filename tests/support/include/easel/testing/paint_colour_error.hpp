#pragma once
// How far a sensed canvas's paints are from the true ones: mean ΔE76 over the painted pixels
// (not the paper, which clips to white whatever the correction) at least `edge_margin_px` from a
// colour edge (where resampling mixes neighbours). For tests of canvas sensing.

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "easel/perception/colour_space.hpp"

namespace easel::testing {

inline double paint_colour_error(const cv::Mat& seen_bgr, const cv::Mat& truth_bgr,
                                 int edge_margin_px) {
  cv::Mat gray, excluded;
  cv::cvtColor(truth_bgr, gray, cv::COLOR_BGR2GRAY);
  cv::Canny(gray, excluded, 10, 30);
  const int k = 2 * edge_margin_px + 1;
  cv::dilate(excluded, excluded, cv::Mat::ones(k, k, CV_8U));
  excluded |= gray > 250;
  const cv::Mat a = perception::bgr_to_lab(seen_bgr), b = perception::bgr_to_lab(truth_bgr);
  double sum = 0.0;
  int n = 0;
  for (int i = 0; i < a.rows; ++i) {
    for (int j = 0; j < a.cols; ++j) {
      if (excluded.at<uchar>(i, j) != 0) {
        continue;
      }
      const auto p = a.at<cv::Vec3f>(i, j), q = b.at<cv::Vec3f>(i, j);
      sum += perception::delta_e76({p[0], p[1], p[2]}, {q[0], q[1], q[2]});
      ++n;
    }
  }
  return n > 0 ? sum / n : 0.0;
}

}  // namespace easel::testing
