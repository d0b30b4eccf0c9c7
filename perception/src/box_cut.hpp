#pragma once
// GrabCut's energy on a coarse grid of the box (Rother, Kolmogorov and Blake 2004): colour terms
// from two Gaussian mixtures (colour_gmm.hpp), a contrast-sensitive Potts term between
// 8-neighbours, minimised by OpenCV's max-flow, the mixtures re-estimated from each cut. On a grid
// of a few ten thousand cells a cut costs a few milliseconds; its line is only as good as the
// grid, so CIFS draws the boundary in a band around it.

#include <opencv2/core.hpp>

#include "colour_gmm.hpp"
#include "easel/perception/guidance.hpp"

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
  /// −log density summed over each box cell's pixels, estimated from its pixel samples (CV_32F,
  /// the grid's size, zero outside the box). The samples, not the cell's mean colour: a mean
  /// averages a texture (a fish's scales, coral) into a colour neither side has.
  [[nodiscard]] cv::Mat unaries(const ColourGmm& gmm) const;
  /// The fitting samples split by `foreground(sample index)`.
  template <typename F>
  void split(F&& foreground, ColourPoints& fg, ColourPoints& bg) const;
  [[nodiscard]] cv::Mat cut_cells(const cv::Mat& fg_cost, const cv::Mat& bg_cost) const;

  BoxSeedOptions o_;
  cv::Size image_size_;
  cv::Rect box_;  ///< in pixels
  int scale_ = 1;
  cv::Point origin_;  ///< the pixel at cell (0, 0)'s corner
  cv::Mat colour_;    ///< CV_32FC3 cell means (BGR)
  cv::Rect cells_;    ///< the box in cells
  cv::Mat weights_;   ///< CV_32FC4 Potts weights to the E, S, SE, SW neighbours
  /// Pixel samples (2 × 2 per cell, or each pixel of 1-px cells) and the cell each lies in.
  ColourPoints samples_;
  std::vector<int> sample_cell_;
  std::vector<cv::Point> sample_pixel_;
  std::vector<std::size_t> box_samples_;  ///< the samples whose cell is in the box
  float per_sample_ = 1;                  ///< the pixels one sample stands for
  std::size_t fit_every_ = 1;             ///< the mixtures are fitted on every this-th sample
};

}  // namespace easel::perception::detail
