#pragma once
// Project-made stereo test data: random-texture fronto-parallel planes at known integer
// disparities.

#include <opencv2/core.hpp>

namespace easel::perception::testing {

struct SyntheticPair {
  cv::Mat left, right;  ///< CV_8UC3
  cv::Mat object_mask;  ///< CV_8U 0/255 in the left view (empty when there is no object)
};

/// A colour texture with detail at the pixel scale (blurred noise), reproducible from `seed`.
[[nodiscard]] cv::Mat random_texture(cv::Size size, unsigned seed);

/// A background plane at `background_disparity`; when `object` is non-empty (CV_8U, left-view
/// mask), a second plane with its own texture at `object_disparity` (larger = nearer) inside it.
[[nodiscard]] SyntheticPair render_planes(cv::Size size, int background_disparity,
                                          const cv::Mat& object, int object_disparity,
                                          unsigned seed);

/// An ellipse mask of the given size, centred at `centre` with semi-axes `axes`.
[[nodiscard]] cv::Mat ellipse_mask(cv::Size size, cv::Point centre, cv::Size axes);

}  // namespace easel::perception::testing
