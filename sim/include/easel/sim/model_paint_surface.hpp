#pragma once
// The studio's canvas painted by planning's 2D paint model (planning::Canvas): the same opaque
// footprint, the same dry-brush rule (coverage = load / opaque_load over the canvas's tooth), the
// same paper. The studio keeps the brush's load (it knows the distance the bristles really
// travelled) and hands it over with every dab.

#include "easel/planning/canvas.hpp"
#include "easel/sim/paint_surface.hpp"

namespace easel::sim {

struct ModelSurfaceOptions {
  double px_per_mm = 2.0;
  /// paper, opaque_load and tooth_seed are used; capacity_mm is not (the studio's
  /// PaintOptions::capacity_mm sets how fast the load falls).
  planning::PaintModelOptions model;
};

class ModelPaintSurface final : public PaintSurface {
 public:
  /// Throws std::invalid_argument for non-positive sizes or resolution, or bad model options.
  ModelPaintSurface(double width_mm, double height_mm, const ModelSurfaceOptions& options = {});
  /// dab.rgb is read as sRGB in 0..1; dab.load sets the coverage, dab.opacity is not used (the
  /// model's paint is opaque).
  void deposit(const Dab& dab) override;
  [[nodiscard]] cv::Mat image_bgr8() const override;
  [[nodiscard]] const planning::Canvas& canvas() const { return canvas_; }

 private:
  planning::Canvas canvas_;
  double px_per_mm_;
};

}  // namespace easel::sim
