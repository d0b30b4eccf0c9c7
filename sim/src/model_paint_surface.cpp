#include "easel/sim/model_paint_surface.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace easel::sim {
namespace {

cv::Size raster_size(double width_mm, double height_mm, double px_per_mm) {
  if (!(width_mm > 0.0) || !(height_mm > 0.0) || !(px_per_mm > 0.0)) {
    throw std::invalid_argument(
        "ModelPaintSurface: width_mm, height_mm and px_per_mm must be positive");
  }
  return {std::max(1, static_cast<int>(std::lround(width_mm * px_per_mm))),
          std::max(1, static_cast<int>(std::lround(height_mm * px_per_mm)))};
}

unsigned char to_byte(double v) {
  return static_cast<unsigned char>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0));
}

}  // namespace

ModelPaintSurface::ModelPaintSurface(double width_mm, double height_mm,
                                     const ModelSurfaceOptions& options)
    : canvas_(raster_size(width_mm, height_mm, options.px_per_mm), 1.0 / options.px_per_mm,
              options.model),
      px_per_mm_(options.px_per_mm) {}

void ModelPaintSurface::deposit(const Dab& dab) {
  const perception::Lab lab = perception::srgb_to_lab(
      cv::Vec3b(to_byte(dab.rgb[0]), to_byte(dab.rgb[1]), to_byte(dab.rgb[2])));
  // planning's pixel centres are at integer coordinates; the dab is in mm from the corner.
  canvas_.deposit({dab.x_mm * px_per_mm_ - 0.5, dab.y_mm * px_per_mm_ - 0.5},
                  dab.radius_mm * px_per_mm_, lab, dab.load);
}

cv::Mat ModelPaintSurface::image_bgr8() const {
  return canvas_.to_bgr();
}

}  // namespace easel::sim
