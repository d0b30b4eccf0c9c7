#include "easel/robot/photo_camera.hpp"

#include <algorithm>
#include <cctype>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

namespace easel::robot {
namespace fs = std::filesystem;
namespace {

bool is_image_file(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" ||
         ext == ".tiff";
}

}  // namespace

DirectoryCamera::DirectoryCamera(fs::path directory) : directory_(std::move(directory)) {
  std::error_code ec;
  if (!fs::is_directory(directory_, ec))
    throw CameraError("camera " + describe() + ": no such directory");
  for (const auto& entry : fs::directory_iterator(directory_, ec))
    if (entry.is_regular_file() && is_image_file(entry.path())) files_.push_back(entry.path());
  if (ec) throw CameraError("camera " + describe() + ": cannot be listed: " + ec.message());
  if (files_.empty()) throw CameraError("camera " + describe() + ": holds no image");
  std::sort(files_.begin(), files_.end());
}

std::string DirectoryCamera::describe() const {
  return "dir:" + directory_.string();
}

CameraFrame DirectoryCamera::capture() {
  if (next_ >= files_.size())
    throw CameraError("camera " + describe() + ": no more images (" +
                      std::to_string(files_.size()) + " delivered)");
  // A file that does not decode is reported once and then skipped, so one bad upload does not
  // block every image after it.
  const std::uint64_t index = next_;
  const fs::path& file = files_[next_++];
  CameraFrame frame;
  frame.image = cv::imread(file.string(), cv::IMREAD_COLOR);
  if (frame.image.empty())
    throw CameraError("camera " + describe() + ": " + file.filename().string() +
                      " is not a readable image");
  std::error_code ec;
  const auto written = fs::last_write_time(file, ec);
  frame.taken_at = ec ? std::chrono::system_clock::now()
                      : std::chrono::time_point_cast<std::chrono::system_clock::duration>(
                            std::chrono::file_clock::to_sys(written));
  frame.index = index;
  return frame;
}

PhotoInbox::PhotoInbox(std::string name, std::chrono::milliseconds wait, std::size_t capacity)
    : name_(std::move(name)), wait_(wait), capacity_(capacity) {
  if (capacity_ == 0) throw std::invalid_argument("photo inbox " + name_ + ": capacity is 0");
}

std::string PhotoInbox::describe() const {
  return "inbox:" + name_;
}

CameraFrame PhotoInbox::capture() {
  std::unique_lock lock(mutex_);
  if (!arrived_.wait_for(lock, wait_, [&] { return closed_ || !photos_.empty(); }))
    throw CameraError("camera " + describe() + ": no photo posted within " +
                      std::to_string(wait_.count()) + " ms");
  if (photos_.empty()) throw CameraError("camera " + describe() + ": closed");
  CameraFrame frame = std::move(photos_.front());
  photos_.pop_front();
  return frame;
}

void PhotoInbox::post(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw std::invalid_argument("photo inbox " + name_ +
                                ": a photo must be a non-empty 8-bit BGR image");
  {
    std::lock_guard lock(mutex_);
    if (closed_) throw CameraError("camera " + describe() + ": closed");
    if (photos_.size() >= capacity_)
      throw CameraError("camera " + describe() + ": already holds " + std::to_string(capacity_) +
                        " photos that were not used");
    photos_.push_back({bgr.clone(), std::chrono::system_clock::now(), next_index_++});
  }
  arrived_.notify_one();
}

void PhotoInbox::close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  arrived_.notify_all();
}

std::size_t PhotoInbox::pending() const {
  std::lock_guard lock(mutex_);
  return photos_.size();
}

}  // namespace easel::robot
