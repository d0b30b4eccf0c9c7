#pragma once
// A camera behind OpenCV's VideoCapture: a V4L2 device (/dev/videoN or an index), or anything
// else VideoCapture opens (a video file, an image sequence "frames/%03d.png"), which is also how
// the tests exercise it on machines without cameras.
//
// Exposure and white balance are locked after the warm-up frames where the device allows it, so
// that the canvas photographed in feedback round 3 has the colours of round 1; which locks the
// device honoured is reported, not assumed.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "easel/robot/camera.hpp"

namespace cv {
class VideoCapture;
}

namespace easel::robot {

struct VideoCaptureOptions {
  /// "/dev/video0", a device index ("0"), or a file or image-sequence pattern.
  std::string device;
  /// cv::VideoCaptureAPIs; -1 = V4L2 for /dev/video* and indices, CAP_ANY otherwise.
  int api = -1;
  int width = 0;  ///< 0 = the device's default (likewise height, fps)
  int height = 0;
  double fps = 0.0;
  std::string fourcc;  ///< four characters, e.g. "MJPG"; empty = the device's default
  /// Given: auto exposure off and this exposure (device units). Not given and lock_exposure: auto
  /// exposure runs during the warm-up frames, then is switched off at the value it reached.
  std::optional<double> exposure;
  bool lock_exposure = true;
  std::optional<double> white_balance_kelvin;  ///< likewise, with lock_white_balance
  bool lock_white_balance = true;
  int warmup_frames = 5;    ///< read and discarded when the device opens
  int max_empty_reads = 5;  ///< consecutive failed reads before capture() gives up
};

/// One property the camera was asked to set, and whether the device took it.
struct PropertyRequest {
  std::string name;
  double value = 0.0;
  bool honoured = false;
};

class VideoCaptureCamera final : public Camera {
 public:
  /// Opens the device and reads the warm-up frames. Throws CameraError naming the device when it
  /// does not exist, cannot be opened (not a camera, or busy) or delivers no frame; throws
  /// std::invalid_argument for bad options.
  explicit VideoCaptureCamera(VideoCaptureOptions options);
  ~VideoCaptureCamera() override;

  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] CameraFrame capture() override;
  [[nodiscard]] const std::vector<PropertyRequest>& property_requests() const { return requests_; }

 private:
  void request(int property, const char* name, double value);
  void lock_after_warmup();

  VideoCaptureOptions options_;
  std::string description_;
  std::unique_ptr<cv::VideoCapture> capture_;
  std::vector<PropertyRequest> requests_;
  std::uint64_t next_index_ = 0;
};

}  // namespace easel::robot
