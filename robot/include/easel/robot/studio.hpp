#pragma once
// The studio around the arm: canvas, paint pots, water cup and drying pad in the robot base frame,
// and how a dip or a wash is performed. A planned trajectory names a colour for a dip; the studio
// says where that pot is. A real arm's studio comes from a studio file (studio_config.hpp).

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "easel/robot/calibration.hpp"

namespace easel::robot {

struct StudioLayout {
  CanvasCalibration canvas;
  /// The calibrated canvas's size (mm). When known (> 0), a trajectory planned for a larger
  /// canvas, or with canvas points off it, is refused before the arm moves.
  double canvas_width_mm = 0.0;
  double canvas_height_mm = 0.0;
  BrushTip brush;
  /// Pot rim centres, base frame (mm), indexed by palette colour.
  std::vector<Eigen::Vector3d> paint_pots_mm;
  /// Water cup rim centre. Without one a wash is refused (never guessed: a real arm would
  /// plunge the brush into whatever is there).
  std::optional<Eigen::Vector3d> water_mm;
  /// A sponge or cloth the brush is pressed onto after every wash, surface centre (mm). Optional.
  std::optional<Eigen::Vector3d> dry_mm;
  double dry_press_mm = 5.0;  ///< how far below the pad's surface the tip presses
  /// Brush orientation at pots, water and pad (rotation matrix, base frame). Default: tool z
  /// straight down.
  Eigen::Matrix3d container_axes = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  double dip_depth_mm = 15.0;            ///< below the rim
  double container_clearance_mm = 40.0;  ///< above the rim before and after a dip or wash
  int wash_repeats = 2;                  ///< up-down rinses per wash
  double container_speed_mm_s = 150.0;
};

}  // namespace easel::robot
