#pragma once
// The brush in the gripper as the robot's stereo head sees it, for the brush-tip calibration of
// the paper's Section IV.B (perception::locate_brush_tip), with the simulator's true tip to
// compare.

#include <Eigen/Core>

#include "easel/sim/arm.hpp"
#include "easel/sim/stereo_head.hpp"

namespace easel::sim {

struct BrushViewOptions {
  double distance_m = 0.35;     ///< from the handle's middle to the left camera
  double elevation_deg = 10.0;  ///< looking down at the brush by this much
  /// Where the handle's middle is, back from the tip along the brush axis (default brush: 25 mm
  /// of bristles plus half the 120 mm handle).
  double handle_middle_from_tip_m = 0.085;
  StereoHead head;  ///< intrinsics and baseline; its pose is replaced
};

/// The head placed side-on to the brush at joints `q`, on the side away from the arm's base, so the
/// brush is seen against the studio rather than in front of the arm. Throws std::invalid_argument
/// for a non-positive distance or a wrong joint count.
[[nodiscard]] StereoHead head_facing_brush(const Arm& arm, const Eigen::VectorXd& q,
                                           const BrushViewOptions& options = {});

/// The true brush tip (the tool frame's origin) in a camera's frame, metres.
[[nodiscard]] Eigen::Vector3d tip_in_camera(const Arm& arm, const Eigen::VectorXd& q,
                                            const Camera& camera);

}  // namespace easel::sim
