#pragma once
// The studio around the arm: canvas, paint pots, water cup and drying pad in the robot base frame,
// and how a dip or a wash is performed. A planned trajectory names a colour for a dip; the studio
// says where that pot is. A real arm's studio comes from a studio file (studio_config.hpp).

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "easel/robot/calibration.hpp"

namespace easel::robot {

/// How the arm moves at and between the studio's places. One set of numbers for the simulated and
/// the real arm: both execute the same ExecutionPlan (execution_plan.hpp), built from these.
struct StudioMoves {
  double dip_depth_mm = 15.0;            ///< below the rim
  double container_clearance_mm = 40.0;  ///< above the rim before and after a dip or wash
  /// Lift off the canvas along its normal before a free-space move to a pot, cup or pad, and the
  /// height the brush comes back to before it descends onto the canvas again.
  double canvas_clearance_mm = 40.0;
  int wash_repeats = 2;       ///< up-down rinses per wash
  double dry_press_mm = 5.0;  ///< how far below the pad's surface the tip presses
  double container_speed_mm_s = 150.0;
  double dwell_s = 0.25;      ///< held at the bottom of every dip and rinse
  double dab_dwell_s = 0.05;  ///< a paint motion without length (a dab) holds the brush down
  double tool_acceleration_mm_s2 = 1200.0;  ///< every linear move (URScript movel a=)
  double joint_speed_rad_s = 1.05;          ///< the free-space moves (movej v=)
  double joint_acceleration_rad_s2 = 1.4;   ///< (movej a=)
};

struct StudioLayout : StudioMoves {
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
  /// Brush orientation at pots, water and pad (rotation matrix, base frame). Default: tool z
  /// straight down.
  Eigen::Matrix3d container_axes = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
};

/// A machine whose brush cannot turn (a gantry: its axes only translate) paints only where the
/// studio's tool z is its brush's: the canvas's into-canvas axis and `container_axes`' z within
/// 8 degrees (cosine 0.99) of `brush_axis` (base frame, unit; a gantry's is -Z). Empty when they
/// are; otherwise what is wrong, for the refusal (GrblDriver::execute, sim::Studio).
[[nodiscard]] std::string fixed_brush_problem(const StudioLayout& studio,
                                              const Eigen::Vector3d& brush_axis);

}  // namespace easel::robot
