#pragma once
// GrabCut's energy on a coarse grid of the box (Rother, Kolmogorov and Blake 2004): colour terms
// from two Gaussian mixtures (colour_gmm.hpp), a contrast-sensitive Potts term between
// 8-neighbours, minimised by OpenCV's max-flow, the mixtures re-estimated from each cut. On a grid
// of a few ten thousand cells a cut costs a few milliseconds; its line is only as good as the
// grid, so CIFS draws the boundary in a band around it.

#include <opencv2/core.hpp>

#include "easel/perception/guidance.hpp"

namespace easel::perception::detail {

/// The cut (CV_8UC1 0/255, the image's size, zero outside `box`) after `o.cut_iterations`
/// iterations, or an empty Mat when the grid has too few cells outside the box to model the
/// background. `box` must lie inside the image and leave pixels outside it.
[[nodiscard]] cv::Mat coarse_box_cut(const cv::Mat& image_bgr, const cv::Rect& box,
                                     const BoxSeedOptions& o);

/// GrabCut's energy of `mask` (CV_8UC1, non-zero = foreground) on the same grid, with the
/// mixtures fitted to `mask` itself: lower is a better-separated, shorter-bounded labelling.
[[nodiscard]] double box_cut_energy(const cv::Mat& image_bgr, const cv::Rect& box,
                                    const cv::Mat& mask, const BoxSeedOptions& o);

}  // namespace easel::perception::detail
