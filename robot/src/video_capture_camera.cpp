#include "easel/robot/video_capture_camera.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <opencv2/videoio.hpp>
#include <stdexcept>

namespace easel::robot {
namespace {

bool is_index(const std::string& device) {
  return !device.empty() && device.size() <= 3 &&
         std::all_of(device.begin(), device.end(),
                     [](unsigned char c) { return std::isdigit(c) != 0; });
}

bool is_v4l2_node(const std::string& device) {
  return device.rfind("/dev/", 0) == 0;
}

// V4L2's exposure-auto control: 1 is manual, 3 is aperture priority (what UVC cameras call auto).
constexpr double v4l2_manual_exposure = 1.0;

}  // namespace

VideoCaptureCamera::VideoCaptureCamera(VideoCaptureOptions options)
    : options_(std::move(options)), capture_(std::make_unique<cv::VideoCapture>()) {
  if (options_.device.empty()) throw std::invalid_argument("camera: `device` is empty");
  if (options_.width < 0 || options_.height < 0 || options_.fps < 0.0)
    throw std::invalid_argument("camera " + options_.device +
                                ": width, height and fps must not be negative");
  if (!options_.fourcc.empty() && options_.fourcc.size() != 4)
    throw std::invalid_argument("camera " + options_.device +
                                ": `fourcc` must be 4 characters, got '" + options_.fourcc + "'");
  if (options_.warmup_frames < 0 || options_.max_empty_reads < 1)
    throw std::invalid_argument("camera " + options_.device +
                                ": warmup_frames must be >= 0 and max_empty_reads >= 1");

  const bool device_like = is_index(options_.device) || is_v4l2_node(options_.device);
  const int api = options_.api >= 0 ? options_.api : (device_like ? cv::CAP_V4L2 : cv::CAP_ANY);
  description_ = (api == cv::CAP_V4L2 ? "v4l2:" : "video:") + options_.device;

  if (is_v4l2_node(options_.device) && !std::filesystem::exists(options_.device))
    throw CameraError("camera " + description_ + ": no such device (is the camera plugged in?)");
  if (!device_like && options_.device.find('%') == std::string::npos &&
      !std::filesystem::exists(options_.device))
    throw CameraError("camera " + description_ + ": no such file");

  const bool opened = is_index(options_.device) ? capture_->open(std::stoi(options_.device), api)
                                                : capture_->open(options_.device, api);
  if (!opened || !capture_->isOpened())
    throw CameraError("camera " + description_ +
                      ": could not be opened (not a video device, no permission, or in use by "
                      "another program)");

  if (!options_.fourcc.empty()) {
    const auto& f = options_.fourcc;
    request(cv::CAP_PROP_FOURCC, "fourcc", cv::VideoWriter::fourcc(f[0], f[1], f[2], f[3]));
  }
  if (options_.width > 0) request(cv::CAP_PROP_FRAME_WIDTH, "width", options_.width);
  if (options_.height > 0) request(cv::CAP_PROP_FRAME_HEIGHT, "height", options_.height);
  if (options_.fps > 0.0) request(cv::CAP_PROP_FPS, "fps", options_.fps);
  if (options_.exposure) {
    request(cv::CAP_PROP_AUTO_EXPOSURE, "auto_exposure", v4l2_manual_exposure);
    request(cv::CAP_PROP_EXPOSURE, "exposure", *options_.exposure);
  }
  if (options_.white_balance_kelvin) {
    request(cv::CAP_PROP_AUTO_WB, "auto_white_balance", 0.0);
    request(cv::CAP_PROP_WB_TEMPERATURE, "white_balance_kelvin", *options_.white_balance_kelvin);
  }

  // A device that opens but never streams (busy, wrong format) shows itself here, before any job
  // relies on it.
  for (int i = 0; i < options_.warmup_frames; ++i)
    (void)capture();
  next_index_ = 0;
  lock_after_warmup();
}

VideoCaptureCamera::~VideoCaptureCamera() = default;

std::string VideoCaptureCamera::describe() const {
  return description_;
}

void VideoCaptureCamera::request(int property, const char* name, double value) {
  requests_.push_back({name, value, capture_->set(property, value)});
}

void VideoCaptureCamera::lock_after_warmup() {
  if (options_.lock_exposure && !options_.exposure) {
    const double reached = capture_->get(cv::CAP_PROP_EXPOSURE);
    request(cv::CAP_PROP_AUTO_EXPOSURE, "auto_exposure", v4l2_manual_exposure);
    request(cv::CAP_PROP_EXPOSURE, "exposure", reached);
  }
  if (options_.lock_white_balance && !options_.white_balance_kelvin) {
    const double reached = capture_->get(cv::CAP_PROP_WB_TEMPERATURE);
    request(cv::CAP_PROP_AUTO_WB, "auto_white_balance", 0.0);
    request(cv::CAP_PROP_WB_TEMPERATURE, "white_balance_kelvin", reached);
  }
}

CameraFrame VideoCaptureCamera::capture() {
  cv::Mat image;
  for (int attempt = 0; attempt < options_.max_empty_reads; ++attempt) {
    if (capture_->read(image) && !image.empty()) break;
    image.release();
  }
  if (image.empty())
    throw CameraError("camera " + description_ + ": returned no frame in " +
                      std::to_string(options_.max_empty_reads) +
                      " reads (unplugged, in use by another program, or the end of the input)");
  CameraFrame frame;
  frame.taken_at = std::chrono::system_clock::now();
  frame.index = next_index_++;
  if (image.depth() != CV_8U)
    throw CameraError("camera " + description_ + ": frames are not 8-bit");
  if (image.channels() == 1) {
    cv::Mat bgr;
    cv::merge(std::vector<cv::Mat>{image, image, image}, bgr);
    frame.image = bgr;
  } else if (image.channels() == 3) {
    frame.image = image;
  } else {
    throw CameraError("camera " + description_ + ": frames have " +
                      std::to_string(image.channels()) + " channels, expected 1 or 3");
  }
  return frame;
}

}  // namespace easel::robot
