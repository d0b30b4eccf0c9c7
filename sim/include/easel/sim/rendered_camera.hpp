#pragma once
// The simulator's cameras as robot::Camera / robot::StereoCamera: a frame is a render of whatever
// the renderer holds, so code written against the studio's camera interface (captures, calibration,
// canvas photos) runs unchanged on the simulated studio. Intrinsics and pose are known exactly.

#include <memory>
#include <string>

#include "easel/robot/camera.hpp"
#include "easel/robot/stereo_camera.hpp"
#include "easel/sim/renderer.hpp"
#include "easel/sim/stereo_head.hpp"

namespace easel::sim {

/// robot::CameraIntrinsics of a simulated pinhole (no distortion).
[[nodiscard]] robot::CameraIntrinsics to_robot_intrinsics(const CameraIntrinsics& intrinsics);

class RenderedCamera final : public robot::Camera {
 public:
  /// Renders with `renderer` (shared: one GL context may serve several cameras; not thread-safe,
  /// like the Renderer). Throws std::invalid_argument for a null renderer.
  RenderedCamera(std::shared_ptr<Renderer> renderer, sim::Camera camera,
                 std::string name = "camera");
  /// "sim:<name>".
  [[nodiscard]] std::string describe() const override;
  /// Throws robot::CameraError naming the camera when rendering fails.
  [[nodiscard]] robot::CameraFrame capture() override;

 private:
  std::shared_ptr<Renderer> renderer_;
  sim::Camera camera_;
  std::string name_;
  std::uint64_t frames_ = 0;
};

/// The stereo head: both views rendered from the same scene state, so the skew is 0.
class RenderedStereoCamera final : public robot::StereoCamera {
 public:
  RenderedStereoCamera(std::shared_ptr<Renderer> renderer, const StereoHead& head);
  [[nodiscard]] std::string describe() const override { return "sim:stereo-head"; }
  [[nodiscard]] robot::StereoFrame capture() override;
  [[nodiscard]] RenderedCamera& left() { return left_; }
  [[nodiscard]] RenderedCamera& right() { return right_; }

 private:
  RenderedCamera left_;
  RenderedCamera right_;
};

}  // namespace easel::sim
