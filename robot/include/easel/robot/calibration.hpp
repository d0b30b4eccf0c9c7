#pragma once
// Where the canvas and the brush tip are, measured with the arm itself.
//
// Handedness: the planner's canvas frame has x to the right and y down the canvas as the painter
// sees it, and z pointing out of the canvas towards the brush. Seen from the brush side that frame
// is left-handed, so it is not a rigid transform of the robot base. The calibration therefore keeps
// a right-handed "canvas tool frame" (x right, y down, z *into* the canvas — the direction the
// brush points) and maps a planned point (x, y, z) to  origin + x·x̂ + y·ŷ − z·ẑ.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace easel::robot {

struct CanvasCalibration {
  Eigen::Vector3d origin_mm =
      Eigen::Vector3d::Zero();  ///< canvas top-left corner, robot base frame
  /// Columns: canvas x (right), canvas y (down), into-canvas normal. A proper rotation.
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();

  /// Planned canvas point (mm) → robot base frame (mm).
  [[nodiscard]] Eigen::Vector3d to_base(double x_mm, double y_mm, double z_mm) const;
  /// Robot base frame (mm) → planned canvas point (mm); inverse of to_base.
  [[nodiscard]] Eigen::Vector3d to_canvas(const Eigen::Vector3d& base_mm) const;
};

/// Three corners touched with the brush tip (the TCP), in the robot base frame.
struct CornerTouches {
  Eigen::Vector3d top_left_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d top_right_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d bottom_left_mm = Eigen::Vector3d::Zero();
};

struct CanvasCalibrationReport {
  CanvasCalibration calibration;
  double width_mm = 0.0;   ///< |top_right − top_left|
  double height_mm = 0.0;  ///< distance of bottom_left from the top edge
  double skew_deg = 0.0;   ///< how far the touched corner angle is from 90°
};

struct CanvasCalibrationOptions {
  double min_edge_mm = 10.0;  ///< shorter edges mean the corners were not touched properly
  double max_skew_deg = 5.0;  ///< beyond this the touches disagree with a rectangular canvas
};

/// Builds the canvas frame from three touched corners: x along the top edge, y orthogonalised from
/// the left edge (Gram–Schmidt, so the top edge is trusted), normal from their cross product.
/// Throws std::invalid_argument naming the problem (corners too close, skew too large).
[[nodiscard]] CanvasCalibrationReport calibrate_canvas(
    const CornerTouches& touches, const CanvasCalibrationOptions& options = {});

/// Brush tip in the flange frame (what URScript's set_tcp takes), mm.
struct BrushTip {
  Eigen::Vector3d offset_mm{0.0, 0.0, 150.0};
};

struct FlangePose {
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
};

struct BrushTipReport {
  BrushTip tip;
  Eigen::Vector3d pivot_mm = Eigen::Vector3d::Zero();  ///< the fixed point touched, base frame
  double rms_residual_mm = 0.0;
};

/// Pivot calibration: the brush tip held on one fixed point while the flange is turned. Solves
/// R_i·t + p_i = c for the tip offset t and the pivot c in the least-squares sense.
/// Throws std::invalid_argument with fewer than 3 poses or when the rotations are too alike to
/// tell.
[[nodiscard]] BrushTipReport calibrate_brush_tip(const std::vector<FlangePose>& poses);

}  // namespace easel::robot
