#pragma once
// The stereo head: two cameras taken together, or one device that delivers both views side by
// side in one frame (common for USB stereo modules, and the only way to get truly simultaneous
// exposures from cheap hardware).

#include <chrono>
#include <memory>
#include <string>

#include "easel/robot/camera.hpp"

namespace easel::robot {

struct StereoFrame {
  CameraFrame left;
  CameraFrame right;
  /// |left.taken_at − right.taken_at|: 0 for a side-by-side device.
  std::chrono::microseconds skew{0};
};

class StereoCamera {
 public:
  virtual ~StereoCamera() = default;
  StereoCamera() = default;
  StereoCamera(const StereoCamera&) = delete;
  StereoCamera& operator=(const StereoCamera&) = delete;

  [[nodiscard]] virtual std::string describe() const = 0;
  /// Throws CameraError naming the camera that failed.
  [[nodiscard]] virtual StereoFrame capture() = 0;
};

struct PairedStereoOptions {
  /// Pairs further apart than this are taken again (an object may move between them).
  std::chrono::milliseconds max_skew{100};
  int attempts = 3;  ///< before capture() gives up on the skew
};

/// Two cameras, left captured first.
class PairedStereoCamera final : public StereoCamera {
 public:
  /// Throws std::invalid_argument for a missing camera or bad options.
  PairedStereoCamera(std::unique_ptr<Camera> left, std::unique_ptr<Camera> right,
                     PairedStereoOptions options = {});
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] StereoFrame capture() override;

 private:
  std::unique_ptr<Camera> left_;
  std::unique_ptr<Camera> right_;
  PairedStereoOptions options_;
};

/// One camera whose frames hold the left view in their left half and the right view in the right.
class SideBySideStereoCamera final : public StereoCamera {
 public:
  explicit SideBySideStereoCamera(std::unique_ptr<Camera> camera);
  [[nodiscard]] std::string describe() const override;
  /// Throws CameraError for a frame of odd width.
  [[nodiscard]] StereoFrame capture() override;

 private:
  std::unique_ptr<Camera> camera_;
};

}  // namespace easel::robot
