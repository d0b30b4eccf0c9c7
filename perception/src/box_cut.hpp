#pragma once
// GrabCut's energy on a coarse grid of the box (Rother, Kolmogorov and Blake 2004): colour terms
// from two Gaussian mixtures (colour_gmm.hpp), a contrast-sensitive Potts term between
// 8-neighbours, minimised by OpenCV's max-flow, the mixtures re-estimated from each cut. On a grid
// of a few ten thousand cells a cut costs a few milliseconds; its line is only as good as the
// grid, so CIFS draws the boundary in a band around it.

#include <opencv2/core.hpp>

#include "colour_gmm.hpp"
#include "easel/perception/guidance.hpp"
#include "grid_cut.hpp"

namespace easel::perception::detail {

/// The grid of one box: the image averaged over cells of `scale` × `scale` pixels aligned with the
/// box's corner (at most `o.cut_cells` in the box), and GrabCut's Potts weights between them.
class BoxCut {
 public:
  /// `box` must lie inside `image_bgr` (CV_8UC3) and leave pixels outside it.
  BoxCut(const cv::Mat& image_bgr, const cv::Rect& box, const BoxSeedOptions& o);

  /// The cut (CV_8UC1 0/255, the image's size, zero outside the box) after `o.cut_iterations`
  /// of GrabCut's iterations from the box, or an empty Mat when the grid has too few cells
  /// outside the box to model the background.
  [[nodiscard]] cv::Mat cut() const;

  /// GrabCut's energy of `mask` (CV_8UC1 of the image's size, non-zero = foreground) over the
  /// box's cells, with the mixtures fitted to `mask` itself (k-means, `o.energy_refits` refits):
  /// lower is a labelling that separates the colours better with a shorter, more
  /// contrast-following boundary.
  [[nodiscard]] double energy(const cv::Mat& mask) const;

 private:
  [[nodiscard]] cv::Mat cells_of(const cv::Mat& mask) const;

  BoxSeedOptions o_;
  cv::Size image_size_;
  cv::Rect box_;  ///< in pixels
  int scale_ = 1;
  cv::Point origin_;     ///< the pixel at cell (0, 0)'s corner
  cv::Mat colour_;       ///< CV_32FC3 cell means (BGR)
  cv::Rect cells_;       ///< the box in cells
  cv::Mat fixed_;        ///< CV_8UC1 per cell: the box's cells free, the rest fixed background
  cv::Mat weights_;      ///< CV_32FC4 Potts weights to the E, S, SE, SW neighbours
  GridSamples samples_;  ///< scored in the box's cells
};

}  // namespace easel::perception::detail
