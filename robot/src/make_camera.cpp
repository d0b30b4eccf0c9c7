#include "easel/robot/make_camera.hpp"

#include <opencv2/videoio.hpp>
#include <stdexcept>

#include "easel/core/query.hpp"
#include "easel/robot/photo_camera.hpp"

namespace easel::robot {
namespace {

struct SplitUri {
  std::string scheme, path, query;
};

SplitUri split(const std::string& uri) {
  const auto colon = uri.find(':');
  if (colon == std::string::npos || colon == 0)
    throw std::invalid_argument("camera '" + uri +
                                "': expected SCHEME:PATH with scheme v4l2, video or dir");
  const auto [path, query] = core::split_query(std::string_view(uri).substr(colon + 1));
  SplitUri s{uri.substr(0, colon), std::string(path), std::string(query)};
  if (s.path.empty()) throw std::invalid_argument("camera '" + uri + "': the path is empty");
  return s;
}

template <typename T>
T number(const std::string& uri, const std::string& key, const std::string& text) {
  const std::optional<T> value = core::parse_number<T>(text);
  if (!value)
    throw std::invalid_argument("camera '" + uri + "': `" + key + "` must be a number, got '" +
                                text + "'");
  if (*value < T{0})
    throw std::invalid_argument("camera '" + uri + "': `" + key + "` must not be negative");
  return *value;
}

// lock | auto | <value>: sets the lock flag and, for a value, the manual setting.
void lock_or_value(const std::string& uri, const std::string& key, const std::string& text,
                   bool& lock, std::optional<double>& manual) {
  if (text == "lock") {
    lock = true;
  } else if (text == "auto") {
    lock = false;
  } else {
    manual = number<double>(uri, key, text);
  }
}

}  // namespace

VideoCaptureOptions parse_video_capture_uri(const std::string& uri) {
  const SplitUri s = split(uri);
  if (s.scheme != "v4l2" && s.scheme != "video")
    throw std::invalid_argument("camera '" + uri + "': scheme '" + s.scheme +
                                "' is not a VideoCapture camera (v4l2 or video)");
  VideoCaptureOptions o;
  o.device = s.path;
  o.api = s.scheme == "v4l2" ? cv::CAP_V4L2 : cv::CAP_ANY;
  std::map<std::string, std::string> options;
  try {
    options = core::parse_query_map(s.query);
  } catch (const core::QueryError& e) {
    throw std::invalid_argument("camera '" + uri + "': " + e.what());
  }
  for (const auto& [key, value] : options) {
    if (key == "width") {
      o.width = number<int>(uri, key, value);
    } else if (key == "height") {
      o.height = number<int>(uri, key, value);
    } else if (key == "fps") {
      o.fps = number<double>(uri, key, value);
    } else if (key == "fourcc") {
      if (value.size() != 4)
        throw std::invalid_argument("camera '" + uri + "': `fourcc` must be 4 characters");
      o.fourcc = value;
    } else if (key == "warmup") {
      o.warmup_frames = number<int>(uri, key, value);
    } else if (key == "exposure") {
      lock_or_value(uri, key, value, o.lock_exposure, o.exposure);
    } else if (key == "wb") {
      lock_or_value(uri, key, value, o.lock_white_balance, o.white_balance_kelvin);
    } else {
      throw std::invalid_argument("camera '" + uri + "': unknown option `" + key +
                                  "` (width, height, fps, fourcc, warmup, exposure, wb)");
    }
  }
  return o;
}

std::unique_ptr<Camera> make_camera(const std::string& uri) {
  const SplitUri s = split(uri);
  if (s.scheme == "dir") {
    if (!s.query.empty())
      throw std::invalid_argument("camera '" + uri + "': dir: takes no options");
    return std::make_unique<DirectoryCamera>(s.path);
  }
  if (s.scheme == "v4l2" || s.scheme == "video")
    return std::make_unique<VideoCaptureCamera>(parse_video_capture_uri(uri));
  throw std::invalid_argument("camera '" + uri + "': unknown scheme '" + s.scheme +
                              "' (v4l2, video or dir)");
}

std::unique_ptr<StereoCamera> make_stereo_camera(const std::string& uri) {
  if (uri.rfind("sbs:", 0) == 0)
    return std::make_unique<SideBySideStereoCamera>(make_camera(uri.substr(4)));
  const auto plus = uri.find('+');
  if (plus == std::string::npos)
    throw std::invalid_argument("stereo camera '" + uri +
                                "': expected sbs:<camera> or <left camera>+<right camera>");
  // The right camera is opened first so that a failure of either leaves nothing half-open.
  auto right = make_camera(uri.substr(plus + 1));
  auto left = make_camera(uri.substr(0, plus));
  return std::make_unique<PairedStereoCamera>(std::move(left), std::move(right));
}

}  // namespace easel::robot
