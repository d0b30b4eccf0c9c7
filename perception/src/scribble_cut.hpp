#pragma once
// GrabCut's energy (Rother, Kolmogorov and Blake 2004) over the whole image on a coarse grid, with
// a trimap's sure pixels fixed: for scribbles, where CIFS's region growing cannot take back a
// region it lost early (a dark cockpit enclosed by a car, grown into from the road), and a
// global cut with colour mixtures fitted to CIFS's own result can. Its line is only as good as
// the grid, so a cut over single pixels redraws it near where it lies, and CIFS draws the
// boundary in a narrow band around that.

#include <opencv2/core.hpp>
#include <vector>

#include "colour_gmm.hpp"
#include "easel/perception/guidance.hpp"
#include "grid_cut.hpp"

namespace easel::perception::detail {

class ScribbleCut {
 public:
  /// `image_bgr` CV_8UC3; `trimap` CV_8UC1 trimap values of its size: a cell holding sure
  /// foreground and no sure background is fixed foreground, and the other way round.
  ScribbleCut(const cv::Mat& image_bgr, const cv::Mat& trimap, const ScribbleCutOptions& o);

  /// The cut (CV_8UC1 0/255, the image's size) after `o.cut_iterations` of GrabCut's iterations,
  /// the first with mixtures fitted to `start` (non-zero = foreground), its line then redrawn
  /// over single pixels within `o.refine_band` px of it; the trimap's sure pixels keep their
  /// label, and only the foreground components that hold sure foreground are kept. Empty when
  /// `start` leaves too few samples on a side to fit its mixture.
  [[nodiscard]] cv::Mat cut(const cv::Mat& start) const;

  [[nodiscard]] int scale() const { return scale_; }

 private:
  [[nodiscard]] cv::Mat marked_components(const cv::Mat& mask) const;
  /// `labels` (CV_8UC1 of the image) with the sure pixels restored, the marked components.
  [[nodiscard]] cv::Mat restore(const cv::Mat& labels) const;
  /// The grid's line (`coarse`, full resolution) redrawn by a cut over the pixels within
  /// `o_.refine_band` px of it, with the grid's mixtures `fg`, `bg` and its lean.
  [[nodiscard]] cv::Mat refine(const cv::Mat& coarse, const ColourGmm& fg,
                               const ColourGmm& bg) const;
  [[nodiscard]] cv::Mat pixel_costs(const cv::Mat& colour, const cv::Mat& fixed,
                                    const ColourGmm& gmm, const cv::Mat& prior,
                                    const cv::Rect& reach) const;
  /// `cost` plus the geodesic prior's cost (empty: none).
  [[nodiscard]] static cv::Mat with_prior(const cv::Mat& cost, const cv::Mat& prior);

  ScribbleCutOptions o_;
  cv::Size image_size_;
  cv::Mat image_;  ///< the image (CV_8UC3), for the pixel-level refinement
  int scale_ = 1;
  cv::Mat colour_;   ///< CV_32FC3 cell means (BGR), the image padded by replication
  cv::Mat fixed_;    ///< CV_8UC1 per cell: kFreeCell, kFixedBackground or kFixedForeground
  cv::Mat weights_;  ///< CV_32FC4 Potts weights to the E, S, SE, SW neighbours
  cv::Mat trimap_;   ///< the sure pixels, restored over the cut at full resolution
  cv::Mat prior_fg_, prior_bg_;  ///< CV_32F geodesic costs of each label per cell, or empty
  GridSamples samples_;
};

}  // namespace easel::perception::detail
