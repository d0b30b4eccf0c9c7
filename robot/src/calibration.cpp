#include "easel/robot/calibration.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace easel::robot {

Eigen::Vector3d CanvasCalibration::to_base(double x_mm, double y_mm, double z_mm) const {
  return origin_mm + axes * Eigen::Vector3d(x_mm, y_mm, -z_mm);
}

Eigen::Vector3d CanvasCalibration::to_canvas(const Eigen::Vector3d& base_mm) const {
  Eigen::Vector3d local = axes.transpose() * (base_mm - origin_mm);
  local.z() = -local.z();
  return local;
}

CanvasCalibrationReport calibrate_canvas(const CornerTouches& touches,
                                         const CanvasCalibrationOptions& options) {
  const Eigen::Vector3d top = touches.top_right_mm - touches.top_left_mm;
  const Eigen::Vector3d left = touches.bottom_left_mm - touches.top_left_mm;
  if (!top.allFinite() || !left.allFinite()) {
    throw std::invalid_argument("calibrate_canvas: corner touches must be finite");
  }
  if (top.norm() < options.min_edge_mm) {
    throw std::invalid_argument("calibrate_canvas: top_right is only " +
                                std::to_string(top.norm()) + " mm from top_left (min_edge_mm " +
                                std::to_string(options.min_edge_mm) + ")");
  }
  if (left.norm() < options.min_edge_mm) {
    throw std::invalid_argument("calibrate_canvas: bottom_left is only " +
                                std::to_string(left.norm()) + " mm from top_left (min_edge_mm " +
                                std::to_string(options.min_edge_mm) + ")");
  }
  const Eigen::Vector3d x = top.normalized();
  const double cos_angle = x.dot(left.normalized());
  const double skew_deg =
      std::abs(std::acos(std::clamp(cos_angle, -1.0, 1.0)) * 180.0 / std::numbers::pi - 90.0);
  if (skew_deg > options.max_skew_deg) {
    throw std::invalid_argument("calibrate_canvas: the touched corners make an angle " +
                                std::to_string(skew_deg) + "° away from square (max_skew_deg " +
                                std::to_string(options.max_skew_deg) + ")");
  }
  const Eigen::Vector3d y = (left - left.dot(x) * x).normalized();
  CanvasCalibrationReport report;
  report.calibration.origin_mm = touches.top_left_mm;
  report.calibration.axes.col(0) = x;
  report.calibration.axes.col(1) = y;
  report.calibration.axes.col(2) = x.cross(y);
  report.width_mm = top.norm();
  report.height_mm = (left - left.dot(x) * x).norm();
  report.skew_deg = skew_deg;
  return report;
}

BrushTipReport calibrate_brush_tip(const std::vector<FlangePose>& poses) {
  if (poses.size() < 3) {
    throw std::invalid_argument("calibrate_brush_tip: needs at least 3 flange poses, got " +
                                std::to_string(poses.size()));
  }
  const auto n = static_cast<Eigen::Index>(poses.size());
  Eigen::MatrixXd a(3 * n, 6);
  Eigen::VectorXd b(3 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& p = poses[static_cast<std::size_t>(i)];
    a.block<3, 3>(3 * i, 0) = p.rotation;
    a.block<3, 3>(3 * i, 3) = -Eigen::Matrix3d::Identity();
    b.segment<3>(3 * i) = -p.position_mm;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& s = svd.singularValues();
  // Rotations about a single axis leave the tip's component along that axis undetermined.
  if (s(s.size() - 1) < 1e-3 * s(0)) {
    throw std::invalid_argument(
        "calibrate_brush_tip: the flange rotations are too alike (turn the flange about at least "
        "two "
        "different axes)");
  }
  const Eigen::VectorXd solution = svd.solve(b);
  BrushTipReport report;
  report.tip.offset_mm = solution.head<3>();
  report.pivot_mm = solution.tail<3>();
  report.rms_residual_mm = std::sqrt((a * solution - b).squaredNorm() / static_cast<double>(n));
  return report;
}

}  // namespace easel::robot
