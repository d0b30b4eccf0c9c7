#pragma once
// The robot's stereo head in the simulator: two identical pinhole cameras, the right one `baseline`
// to the left camera's +x, rendered with the offscreen Renderer, and the calibration the stereo
// stage reads (perception's StereoCalibration: an ideal, already rectified pair, lengths in
// metres).

#include <Eigen/Geometry>

#include "easel/perception/stereo_calibration.hpp"
#include "easel/sim/renderer.hpp"

namespace easel::sim {

struct StereoHead {
  CameraIntrinsics intrinsics{640, 480, 520.0, 520.0, 319.5, 239.5};  ///< both cameras
  Eigen::Isometry3d left_pose = Eigen::Isometry3d::Identity();        ///< left camera in the world
  double baseline_m = 0.06;
  double near_m = 0.02;
  double far_m = 20.0;

  [[nodiscard]] Camera left() const;
  [[nodiscard]] Camera right() const;
  /// M1 = M2 from the intrinsics, no distortion, R = I, T = (-baseline, 0, 0) (right from left, as
  /// cv::stereoCalibrate reports it), rectification by cv::stereoRectify. Throws
  /// std::invalid_argument for a non-positive baseline or bad intrinsics.
  [[nodiscard]] perception::StereoCalibration calibration() const;
};

struct StereoFrames {
  RenderResult left;
  RenderResult right;
};

/// Renders both cameras of the head.
[[nodiscard]] StereoFrames render_stereo(Renderer& renderer, const StereoHead& head);

}  // namespace easel::sim
