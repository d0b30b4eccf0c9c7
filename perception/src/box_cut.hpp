#pragma once
// PROTOTYPE (measured worse, reverted in the next commit; docs/perception-guidance.md): the box's
// coarse graph cut — GrabCut's energy, a colour term per cell and a contrast-sensitive Potts term
// between 8-neighbours, minimised by OpenCV's max-flow on a grid coarse enough to be cheap.

#include <opencv2/core.hpp>

namespace easel::perception::detail {

struct BoxCutGrid {
  int scale = 1;    ///< full-resolution pixels per grid cell side
  cv::Rect box;     ///< the box in full-resolution pixels (clipped to the image)
  cv::Mat colour;   ///< CV_32FC3 cell means of the box and a one-cell rim (BGR)
  cv::Mat valid;    ///< CV_8UC1 non-zero where a cell has pixels
  cv::Rect cells;   ///< the box in `colour`'s cells
  cv::Mat weights;  ///< CV_32FC4 the Potts weights to the E, S, SE, SW neighbours
};

[[nodiscard]] BoxCutGrid make_box_grid(const cv::Mat& image_bgr, const cv::Rect& box, int scale,
                                       double smoothness);

/// The minimum cut inside the grid's box, `llr` (CV_32F, full resolution) the colour term.
[[nodiscard]] cv::Mat box_cut(const BoxCutGrid& grid, const cv::Mat& llr, cv::Size image_size);

}  // namespace easel::perception::detail
