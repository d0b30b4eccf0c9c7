#include "easel/robot/stereo_camera.hpp"

#include <stdexcept>

namespace easel::robot {

PairedStereoCamera::PairedStereoCamera(std::unique_ptr<Camera> left, std::unique_ptr<Camera> right,
                                       PairedStereoOptions options)
    : left_(std::move(left)), right_(std::move(right)), options_(options) {
  if (!left_ || !right_) throw std::invalid_argument("stereo camera: both cameras are required");
  if (options_.attempts < 1 || options_.max_skew.count() < 0)
    throw std::invalid_argument("stereo camera: attempts must be >= 1 and max_skew >= 0");
}

std::string PairedStereoCamera::describe() const {
  return left_->describe() + "+" + right_->describe();
}

StereoFrame PairedStereoCamera::capture() {
  std::chrono::microseconds worst{0};
  for (int attempt = 0; attempt < options_.attempts; ++attempt) {
    StereoFrame frame;
    frame.left = left_->capture();
    frame.right = right_->capture();
    const auto skew = frame.left.taken_at - frame.right.taken_at;
    frame.skew = std::chrono::abs(std::chrono::duration_cast<std::chrono::microseconds>(skew));
    if (frame.skew <= options_.max_skew) return frame;
    worst = std::max(worst, frame.skew);
  }
  throw CameraError("stereo camera " + describe() + ": left and right frames were " +
                    std::to_string(worst.count() / 1000) + " ms apart in " +
                    std::to_string(options_.attempts) + " attempts (max_skew " +
                    std::to_string(options_.max_skew.count()) + " ms)");
}

SideBySideStereoCamera::SideBySideStereoCamera(std::unique_ptr<Camera> camera)
    : camera_(std::move(camera)) {
  if (!camera_) throw std::invalid_argument("side-by-side stereo camera: the camera is required");
}

std::string SideBySideStereoCamera::describe() const {
  return "sbs:" + camera_->describe();
}

StereoFrame SideBySideStereoCamera::capture() {
  CameraFrame both = camera_->capture();
  if (both.image.cols % 2 != 0)
    throw CameraError("stereo camera " + describe() + ": frame width " +
                      std::to_string(both.image.cols) +
                      " is odd, so it is not two views side by side");
  const int half = both.image.cols / 2;
  StereoFrame frame;
  frame.left = {both.image.colRange(0, half).clone(), both.taken_at, both.index};
  frame.right = {both.image.colRange(half, both.image.cols).clone(), both.taken_at, both.index};
  return frame;
}

}  // namespace easel::robot
