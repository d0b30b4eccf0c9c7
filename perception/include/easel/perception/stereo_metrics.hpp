#pragma once
// Disparity error rates against ground truth, with the Middlebury v2 conventions of ALGORITHMS.md
// §2.4.

#include <opencv2/core.hpp>

#include "easel/perception/disparity.hpp"

namespace easel::perception {

struct BadPixelRates {
  double bad1 = 0.0;  ///< percent of scored pixels with |d − gt| > 1 px (invalid counts as bad)
  double bad2 = 0.0;  ///< the same with 2 px
  double invalid = 0.0;  ///< percent of scored pixels without a valid disparity
  long scored = 0;       ///< pixels with GT > 0 outside the border
};

/// `truth`: one channel (8- or 16-bit), value / `scale` = disparity in pixels, 0 = unknown (not
/// scored). A `border` of pixels on every side is not scored. Throws std::invalid_argument for a
/// size mismatch, a multi-channel truth, scale ≤ 0 or a negative border.
[[nodiscard]] BadPixelRates bad_pixel_rates(const DisparityMap& map, const cv::Mat& truth,
                                            double scale, int border = 10);

}  // namespace easel::perception
