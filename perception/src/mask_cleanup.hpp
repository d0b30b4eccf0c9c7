#pragma once
// The clean-up shared by the rough-mask makers (3D background subtraction, depth-only foreground):
// speckles opened away, cracks closed, holes filled, components labelled with their areas.

#include <opencv2/core.hpp>

namespace easel::perception::detail {

/// 3×3 openings then closings on a CV_8U 0/255 mask, in place.
void open_and_close(cv::Mat& mask, int open_iterations, int close_iterations);

/// Background regions (4-connected) that do not touch the image border become foreground.
void fill_enclosed_holes(cv::Mat& mask);

/// 8-connected components of a 0/255 mask: `labels` (CV_32S, 0 = background) and their areas.
struct MaskComponents {
  cv::Mat labels;
  std::vector<int> areas;  ///< areas[0] is the background's
  [[nodiscard]] int count() const { return static_cast<int>(areas.size()); }
};
[[nodiscard]] MaskComponents label_components(const cv::Mat& mask);

/// 255 where `keep[label]` is set, 0 elsewhere.
[[nodiscard]] cv::Mat mask_of(const MaskComponents& components, const std::vector<char>& keep);

}  // namespace easel::perception::detail
