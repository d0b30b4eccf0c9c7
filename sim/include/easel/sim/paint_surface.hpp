#pragma once
// Where the simulated brush leaves paint. The studio only talks to this interface; the default is
// ModelPaintSurface (planning's 2D paint model, model_paint_surface.hpp), so the simulated canvas
// and the planner's digital twin deposit paint by the same rule. RasterPaintSurface is a
// translucent alternative.

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>

namespace easel::sim {

/// One footprint of the brush on the canvas, in the canvas frame (mm, planning convention).
struct Dab {
  double x_mm = 0.0;
  double y_mm = 0.0;
  double radius_mm = 1.0;
  Eigen::Vector3d rgb = Eigen::Vector3d::Zero();  ///< 0..1
  double opacity = 1.0;  ///< 0..1, already scaled by the brush's paint load
  double load = 1.0;     ///< 0..1, the brush's paint load (what planning's paint model uses)
};

class PaintSurface {
 public:
  virtual ~PaintSurface() = default;
  virtual void deposit(const Dab& dab) = 0;
  /// The canvas as an 8-bit BGR image, row 0 at the canvas's top edge.
  [[nodiscard]] virtual cv::Mat image_bgr8() const = 0;
};

struct RasterSurfaceOptions {
  double px_per_mm = 2.0;
  Eigen::Vector3d background_rgb = Eigen::Vector3d(0.96, 0.95, 0.92);  ///< primed canvas
};

/// Alpha-composites round dabs with a soft (one pixel) edge into a float RGB raster.
class RasterPaintSurface final : public PaintSurface {
 public:
  /// Throws std::invalid_argument for non-positive sizes or resolution.
  RasterPaintSurface(double width_mm, double height_mm, const RasterSurfaceOptions& options = {});
  void deposit(const Dab& dab) override;
  [[nodiscard]] cv::Mat image_bgr8() const override;
  [[nodiscard]] double px_per_mm() const { return px_per_mm_; }

 private:
  cv::Mat3f rgb_;
  double px_per_mm_;
};

}  // namespace easel::sim
