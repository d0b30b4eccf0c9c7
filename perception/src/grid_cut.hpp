#pragma once
// What the coarse-grid graph cuts (box_cut.hpp, scribble_cut.hpp) share: the forward half of the
// 8-neighbourhood and GrabCut's contrast-sensitive Potts weights between grid cells.

#include <opencv2/core.hpp>

namespace easel::perception::detail {

/// The forward half of the 8-neighbourhood: E, S, SE, SW.
inline constexpr int kDx[4] = {1, 0, 1, -1};
inline constexpr int kDy[4] = {0, 1, 1, 1};

/// GrabCut's Potts weights γ/dist · exp(−β|Δc|²) between the cells of `r` and their forward
/// neighbours in it (CV_32FC4, the size of `colour`, zero elsewhere), β = 1 / (2 ⟨|Δc|²⟩) over the
/// same pairs; times the cell's side `scale`, the length of boundary a cut between two cells
/// stands for. `colour` is CV_32FC3 cell means.
[[nodiscard]] cv::Mat potts_weights(const cv::Mat& colour, const cv::Rect& r, double smoothness,
                                    int scale);

}  // namespace easel::perception::detail
