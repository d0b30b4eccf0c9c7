#pragma once
// Where the image lands on the canvas. Planning happens in image pixels (that is where the mask and
// the labels live); everything handed to a robot is in canvas millimetres. The mapping between the
// two is a uniform scale and an offset, kept explicit so that every output can state it.

#include <opencv2/core.hpp>

namespace easel::planning {

struct CanvasMapping {
  cv::Size image_size;         ///< pixels
  double canvas_width_mm = 0;  ///< the whole canvas, which may be larger than the image's footprint
  double canvas_height_mm = 0;
  double mm_per_px = 0;   ///< uniform scale
  cv::Point2d offset_mm;  ///< canvas position of the image's top-left corner (pixel (0,0)'s corner)

  /// Pixel coordinates (pixel centres at integers) to canvas millimetres, and back.
  [[nodiscard]] cv::Point2d to_canvas(cv::Point2d px) const {
    return {offset_mm.x + (px.x + 0.5) * mm_per_px, offset_mm.y + (px.y + 0.5) * mm_per_px};
  }
  [[nodiscard]] cv::Point2d to_image(cv::Point2d mm) const {
    return {(mm.x - offset_mm.x) / mm_per_px - 0.5, (mm.y - offset_mm.y) / mm_per_px - 0.5};
  }
  [[nodiscard]] double to_px(double mm) const { return mm / mm_per_px; }
  [[nodiscard]] double to_mm(double px) const { return px * mm_per_px; }
};

/// The largest uniform scale that fits the image inside the canvas less `margin_mm` on every side,
/// centred. Throws std::invalid_argument naming the field for a non-positive size or a margin that
/// leaves no room.
[[nodiscard]] CanvasMapping fit_image_to_canvas(cv::Size image_size, double canvas_width_mm,
                                                double canvas_height_mm, double margin_mm = 0.0);

/// Throws std::invalid_argument when the mapping is unusable (non-positive sizes or scale).
void validate(const CanvasMapping& mapping);

}  // namespace easel::planning
