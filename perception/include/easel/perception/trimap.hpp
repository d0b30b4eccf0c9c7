#pragma once
// The automatic marking for segmentation (the seed's "fixed number of dilations and erosions", Fig.
// 6a): sure foreground = the rough mask eroded n_e times, sure background = outside the mask
// dilated n_d times, unknown = the band between. Each step is one 3×3 erosion or dilation.

#include <opencv2/core.hpp>

namespace easel::perception {

constexpr unsigned char kTrimapBackground = 0;
constexpr unsigned char kTrimapUnknown = 128;
constexpr unsigned char kTrimapForeground = 255;

struct TrimapOptions {
  /// n_e and n_d; a negative value means "scaled to the image": round(fraction · min(width,
  /// height)), at least 1. At the robot's 280×200 the default fractions give 4 and 6 (ALGORITHMS.md
  /// §2.2: 3–6).
  int erosions = -1;
  int dilations = -1;
  double erosion_fraction = 0.02;
  double dilation_fraction = 0.03;
};

/// Throws std::invalid_argument naming the first bad field.
void validate(const TrimapOptions& options);

struct Trimap {
  cv::Mat labels;  ///< CV_8U: kTrimapBackground / kTrimapUnknown / kTrimapForeground
  int erosions = 0;
  int dilations = 0;
  [[nodiscard]] double share(unsigned char label) const;  ///< fraction of pixels with `label`
};

/// `rough_mask`: CV_8UC1, non-zero = foreground. Throws std::invalid_argument when the mask is
/// empty (no foreground at all) or when the erosions leave no sure foreground (say how many and the
/// mask size).
[[nodiscard]] Trimap make_trimap(const cv::Mat& rough_mask, const TrimapOptions& options = {});

/// The counts actually used for an image of `size`.
[[nodiscard]] int resolved_erosions(const TrimapOptions& options, const cv::Size& size);
[[nodiscard]] int resolved_dilations(const TrimapOptions& options, const cv::Size& size);

}  // namespace easel::perception
