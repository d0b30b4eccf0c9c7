#pragma once
// The matting band from the colour-mixing state (docs/perception-cifs.md, "The mixing band").
//
// A mixed pixel — part foreground, part background, as at a blurred or fine boundary — has a
// colour near the segment between a foreground and a background colour and far from both; a pure
// pixel of a textured object is far from the segment or near one of its own side's colours. Near
// the cut, each pixel is tested with the nearest foreground and background samples beyond a probe
// distance from the cut line; the band's half-width at each cut-line pixel then follows how many
// mixed pixels lie across the line there (a median along the line, so single texture pixels do not
// widen it). Sharp edges get a narrow band, blurred ones a wide band: the width the sampling
// estimator needs, which no fixed number of erosions gives at both.

#include <opencv2/core.hpp>

namespace easel::perception::cifs {

struct MixingBandOptions {
  double ratio = 0.5;          ///< mixed: segment distance < ratio × nearest-sample distance
  double min_distance = 10.0;  ///< … and the nearest-sample distance above this (8-bit RGB)
  /// px from the cut line: the tested zone (samples come from beyond it), also the largest band
  /// radius; must be below search_radius.
  int probe_radius = 6;
  int samples = 8;         ///< nearest foreground and background samples per tested pixel
  int search_radius = 15;  ///< px
};

/// `mask`: the cut (0 / 255); `unknown`: the trimap's unknown region (non-zero). Returns the band
/// (0 / 255, inside `unknown`); `mixed`, when given, receives the mixed pixels.
[[nodiscard]] cv::Mat mixing_band(const cv::Mat& image, const cv::Mat& mask, const cv::Mat& unknown,
                                  const MixingBandOptions& options, cv::Mat* mixed = nullptr);

}  // namespace easel::perception::cifs
