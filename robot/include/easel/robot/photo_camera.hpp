#pragma once
// Cameras without a device: photos that arrive as files or through the API. A studio with a real
// arm but no camera on the canvas asks the user for a photo each feedback round; these are the
// cameras that hand such photos to the pipeline as if a camera had taken them.

#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include "easel/robot/camera.hpp"

namespace easel::robot {

/// The images of a directory, one per capture(), in file-name order (.png .jpg .jpeg .bmp .tif
/// .tiff, case-insensitive). The listing is taken when the camera is made.
class DirectoryCamera final : public Camera {
 public:
  /// Throws CameraError when `directory` does not exist or holds no image.
  explicit DirectoryCamera(std::filesystem::path directory);

  [[nodiscard]] std::string describe() const override;
  /// Throws CameraError naming the file that does not decode, or when every image was delivered.
  [[nodiscard]] CameraFrame capture() override;
  [[nodiscard]] std::size_t remaining() const { return files_.size() - next_; }

 private:
  std::filesystem::path directory_;
  std::vector<std::filesystem::path> files_;
  std::size_t next_ = 0;
};

/// Photos posted from elsewhere (an HTTP upload): post() queues one, capture() takes the oldest
/// and waits up to `wait` for one to arrive. post() and capture() may be called from different
/// threads.
class PhotoInbox final : public Camera {
 public:
  explicit PhotoInbox(std::string name, std::chrono::milliseconds wait = std::chrono::minutes(10),
                      std::size_t capacity = 4);

  [[nodiscard]] std::string describe() const override;
  /// Throws CameraError when no photo arrived within the wait or the inbox was closed.
  [[nodiscard]] CameraFrame capture() override;
  /// Throws std::invalid_argument for an empty or non-8-bit-BGR image, CameraError when full.
  void post(const cv::Mat& bgr);
  /// Wakes a waiting capture() with an error; later posts are refused.
  void close();
  [[nodiscard]] std::size_t pending() const;

 private:
  std::string name_;
  std::chrono::milliseconds wait_;
  std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable arrived_;
  std::deque<CameraFrame> photos_;
  std::uint64_t next_index_ = 0;
  bool closed_ = false;
};

}  // namespace easel::robot
