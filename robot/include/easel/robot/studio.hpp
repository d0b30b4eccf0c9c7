#pragma once
// The studio around the arm: canvas, paint pots and water cup in the robot base frame, and how a
// dip or a wash is performed. A planned trajectory names a colour for a dip; the studio says where
// that pot is.

#include <Eigen/Core>
#include <vector>

#include "easel/robot/calibration.hpp"

namespace easel::robot {

struct StudioLayout {
  CanvasCalibration canvas;
  BrushTip brush;
  /// Pot rim centres, base frame (mm), indexed by palette colour.
  std::vector<Eigen::Vector3d> paint_pots_mm;
  Eigen::Vector3d water_mm{300.0, -300.0, 50.0};
  /// Brush orientation at pots and water (rotation matrix, base frame). Default: tool z straight
  /// down.
  Eigen::Matrix3d container_axes = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  double dip_depth_mm = 15.0;            ///< below the rim
  double container_clearance_mm = 40.0;  ///< above the rim before and after a dip or wash
  int wash_repeats = 2;                  ///< up-down rinses per wash
  double container_speed_mm_s = 150.0;
};

}  // namespace easel::robot
