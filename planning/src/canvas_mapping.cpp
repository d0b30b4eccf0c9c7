#include "easel/planning/canvas_mapping.hpp"

#include <algorithm>
#include <stdexcept>

namespace easel::planning {

CanvasMapping fit_image_to_canvas(cv::Size image_size, double canvas_width_mm,
                                  double canvas_height_mm, double margin_mm) {
  if (image_size.width <= 0 || image_size.height <= 0) {
    throw std::invalid_argument("canvas mapping: image size must be positive");
  }
  if (!(canvas_width_mm > 0.0)) {
    throw std::invalid_argument("canvas mapping: canvas_width_mm must be positive");
  }
  if (!(canvas_height_mm > 0.0)) {
    throw std::invalid_argument("canvas mapping: canvas_height_mm must be positive");
  }
  if (!(margin_mm >= 0.0) || 2 * margin_mm >= std::min(canvas_width_mm, canvas_height_mm)) {
    throw std::invalid_argument(
        "canvas mapping: margin_mm must be >= 0 and leave room on the canvas");
  }
  CanvasMapping m;
  m.image_size = image_size;
  m.canvas_width_mm = canvas_width_mm;
  m.canvas_height_mm = canvas_height_mm;
  const double usable_w = canvas_width_mm - 2 * margin_mm;
  const double usable_h = canvas_height_mm - 2 * margin_mm;
  m.mm_per_px = std::min(usable_w / image_size.width, usable_h / image_size.height);
  m.offset_mm = {(canvas_width_mm - m.mm_per_px * image_size.width) / 2,
                 (canvas_height_mm - m.mm_per_px * image_size.height) / 2};
  return m;
}

void validate(const CanvasMapping& m) {
  if (m.image_size.width <= 0 || m.image_size.height <= 0) {
    throw std::invalid_argument("canvas mapping: image size must be positive");
  }
  if (!(m.canvas_width_mm > 0.0) || !(m.canvas_height_mm > 0.0)) {
    throw std::invalid_argument("canvas mapping: canvas size must be positive");
  }
  if (!(m.mm_per_px > 0.0))
    throw std::invalid_argument("canvas mapping: mm_per_px must be positive");
}

}  // namespace easel::planning
