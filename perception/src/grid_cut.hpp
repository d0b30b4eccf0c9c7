#pragma once
// What the coarse-grid graph cuts (box_cut.hpp, scribble_cut.hpp) share: the forward half of the
// 8-neighbourhood, GrabCut's contrast-sensitive Potts weights between grid cells, the pixel
// samples the colour mixtures are fitted on and the colour terms summed over, and one max-flow
// over the cells that are not fixed.

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "colour_gmm.hpp"

namespace easel::perception::detail {

/// The forward half of the 8-neighbourhood: E, S, SE, SW.
inline constexpr int kDx[4] = {1, 0, 1, -1};
inline constexpr int kDy[4] = {0, 1, 1, 1};

/// A grid cell's state in cut_grid: free, or fixed to a label by the guidance.
inline constexpr std::uint8_t kFreeCell = 0, kFixedBackground = 1, kFixedForeground = 2;

/// GrabCut's Potts weights γ/dist · exp(−β|Δc|²) between the cells of `r` and their forward
/// neighbours in it (CV_32FC4, the size of `colour`, zero elsewhere), β = 1 / (2 ⟨|Δc|²⟩) over the
/// same pairs; times the cell's side `scale`, the length of boundary a cut between two cells
/// stands for. `colour` is CV_32FC3 cell means.
[[nodiscard]] cv::Mat potts_weights(const cv::Mat& colour, const cv::Rect& r, double smoothness,
                                    int scale);

/// One max-flow over the cells `fixed` (CV_8UC1, kFreeCell / kFixedBackground /
/// kFixedForeground) leaves free, with `fg_cost` / `bg_cost` (CV_32F) their costs of each label and
/// `weights` (potts_weights) between neighbours: a Potts edge to a fixed cell adds to the free
/// cell's cost of taking the other label. Returns the grid's labels (CV_8UC1, 255 = foreground).
[[nodiscard]] cv::Mat cut_grid(const cv::Mat& fixed, const cv::Mat& weights, const cv::Mat& fg_cost,
                               const cv::Mat& bg_cost);

/// The Potts term of a labelling of the grid (CV_8UC1, non-zero = foreground): `weights` summed
/// over the neighbour pairs it separates.
[[nodiscard]] double boundary_energy(const cv::Mat& label, const cv::Mat& weights);

/// Pixel samples of a grid of `scale` × `scale` px cells whose cell (0, 0) starts at `origin`:
/// 2 × 2 per cell, a quarter and three quarters along its side (each pixel of 1-px cells), held
/// to the image where a cell hangs over its edge. The mixtures are fitted on and the colour terms
/// summed over the samples, not the cell means: a mean averages a texture (a fish's scales,
/// coral) into a colour neither side has.
class GridSamples {
 public:
  GridSamples() = default;
  /// `scored`: the cells whose samples unaries() and data_energy() count (the rest of the grid is
  /// fixed, so its colour terms are never needed); about `fit_samples` samples are fitted on.
  GridSamples(const cv::Mat& image_bgr, cv::Point origin, int scale, cv::Size grid,
              const cv::Rect& scored, int fit_samples);

  /// The fitting samples split by the label of their cell in `cells` (CV_8UC1 of the grid,
  /// non-zero = foreground) ...
  void split_by_cells(const cv::Mat& cells, ColourPoints& fg, ColourPoints& bg) const;
  /// ... or of their pixel in `mask` (CV_8UC1 of the image).
  void split_by_pixels(const cv::Mat& mask, ColourPoints& fg, ColourPoints& bg) const;

  /// −log density under `gmm` summed over each scored cell's pixels, estimated from its samples
  /// (CV_32F of the grid, zero elsewhere).
  [[nodiscard]] cv::Mat unaries(const ColourGmm& gmm) const;

  /// The colour term of `mask` (CV_8UC1 of the image, non-zero = foreground): each scored sample
  /// under its own pixel's side's mixture, so a boundary cell is not charged for its other side.
  [[nodiscard]] double data_energy(const cv::Mat& mask, const ColourGmm& fg,
                                   const ColourGmm& bg) const;

 private:
  template <typename F>
  void split(F&& foreground, ColourPoints& fg, ColourPoints& bg) const;

  cv::Size grid_;
  ColourPoints samples_;
  std::vector<int> cell_;            ///< each sample's cell (row-major in the grid)
  std::vector<cv::Point> pixel_;     ///< each sample's pixel
  std::vector<std::size_t> scored_;  ///< the samples whose cell is in `scored`
  float per_sample_ = 1;             ///< the pixels one sample stands for
  std::size_t fit_every_ = 1;        ///< the mixtures are fitted on every this-th sample
};

}  // namespace easel::perception::detail
