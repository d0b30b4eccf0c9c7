#pragma once
// The cameras a studio sees through: the stereo head that gives a job its input and the view of the
// canvas for feedback. A real studio uses VideoCapture devices or photos posted to a job; the
// simulator renders. All of them hand out the same thing: an 8-bit BGR image with the time it was
// taken, so the perception code never knows which camera it looks through.

#include <Eigen/Geometry>
#include <chrono>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>
#include <string>

namespace easel::robot {

/// A camera could not deliver a frame. `what()` names the device and the reason.
class CameraError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CameraFrame {
  cv::Mat image;  ///< 8-bit BGR
  std::chrono::system_clock::time_point taken_at;
  std::uint64_t index = 0;  ///< 0 for the first frame this camera delivered
};

/// Pinhole intrinsics as OpenCV calibrates them.
struct CameraIntrinsics {
  cv::Size image_size;
  cv::Matx33d camera_matrix = cv::Matx33d::eye();
  cv::Mat distortion;  ///< 1×N CV_64F (empty = none)
};

class Camera {
 public:
  virtual ~Camera() = default;
  Camera() = default;
  Camera(const Camera&) = delete;
  Camera& operator=(const Camera&) = delete;

  /// Where the frames come from, for messages: "v4l2:/dev/video0", "dir:photos", ...
  [[nodiscard]] virtual std::string describe() const = 0;
  /// Blocks until a frame is available. Throws CameraError (naming describe()) when none comes.
  [[nodiscard]] virtual CameraFrame capture() = 0;
  /// Known once calibrated; the caller may also set them (see set_intrinsics).
  [[nodiscard]] const std::optional<CameraIntrinsics>& intrinsics() const { return intrinsics_; }
  void set_intrinsics(CameraIntrinsics intrinsics) { intrinsics_ = std::move(intrinsics); }
  /// The camera's pose in the studio (robot base) frame, when known: camera-from-world inverse,
  /// i.e. maps camera coordinates to base coordinates.
  [[nodiscard]] const std::optional<Eigen::Isometry3d>& pose() const { return pose_; }
  void set_pose(const Eigen::Isometry3d& base_from_camera) { pose_ = base_from_camera; }

 private:
  std::optional<CameraIntrinsics> intrinsics_;
  std::optional<Eigen::Isometry3d> pose_;
};

}  // namespace easel::robot
