#include "easel/pipeline/canvas_photos.hpp"

#include <array>
#include <opencv2/imgproc.hpp>
#include <utility>

namespace easel::pipeline {
namespace {

constexpr std::array<std::pair<CanvasSource, const char*>, 4> kSources{{
    {CanvasSource::none, "none"},
    {CanvasSource::rendered, "rendered"},
    {CanvasSource::camera, "camera"},
    {CanvasSource::posted, "posted"},
}};

}  // namespace

const char* to_string(CanvasSource source) {
  for (const auto& [s, name] : kSources) {
    if (s == source) return name;
  }
  return "unknown";
}

CanvasSource canvas_source_from_string(const std::string& name) {
  for (const auto& [s, n] : kSources) {
    if (name == n) return s;
  }
  throw std::invalid_argument("canvas: unknown canvas source '" + name +
                              "' (expected none, rendered, camera or posted)");
}

LocatedCanvasPhoto canvas_from_photo(const cv::Mat& photo, const CanvasPhotoOptions& options) {
  if (photo.empty()) throw CanvasPhotoError("canvas photo: the image is empty");
  if (photo.depth() != CV_8U || (photo.channels() != 3 && photo.channels() != 1)) {
    throw CanvasPhotoError("canvas photo: expected an 8-bit colour or gray image");
  }
  if (photo.cols < options.min_width || photo.rows < options.min_height) {
    throw CanvasPhotoError("canvas photo: " + std::to_string(photo.cols) + "x" +
                           std::to_string(photo.rows) + " is smaller than the minimum " +
                           std::to_string(options.min_width) + "x" +
                           std::to_string(options.min_height));
  }
  cv::Mat bgr = photo;
  if (photo.channels() == 1) cv::cvtColor(photo, bgr, cv::COLOR_GRAY2BGR);
  perception::CanvasLocateOptions locate;
  locate.layout = options.layout;
  const perception::CanvasLocation location = perception::locate_canvas(bgr, locate);
  perception::RectifyCanvasOptions rectify;
  rectify.px_per_mm = options.px_per_mm;
  rectify.colour_model = options.colour_model;
  LocatedCanvasPhoto out;
  out.view = {perception::rectify_canvas(bgr, location, options.layout, rectify),
              options.px_per_mm};
  out.photo = bgr;
  out.reprojection_rms_px = location.reprojection_rms_px;
  return out;
}

CanvasPhotoOptions CanvasInbox::photo_options() const {
  CanvasPhotoOptions o = options_;
  const std::lock_guard lock(mutex_);
  o.colour_model = colour_model_;
  return o;
}

void CanvasInbox::set_colour_model(std::optional<perception::ColourModel> model) {
  if (model) model->validate();
  const std::lock_guard lock(mutex_);
  colour_model_ = std::move(model);
}

void CanvasInbox::open(int round) {
  const std::lock_guard lock(mutex_);
  round_ = round;
  photo_.reset();
}

void CanvasInbox::close() {
  const std::lock_guard lock(mutex_);
  round_.reset();
  photo_.reset();
}

std::optional<int> CanvasInbox::waiting_for() const {
  const std::lock_guard lock(mutex_);
  return round_;
}

LocatedCanvasPhoto CanvasInbox::offer(const cv::Mat& photo) {
  if (!waiting_for()) throw NoCanvasRequested("no job is waiting for a canvas photo");
  LocatedCanvasPhoto located = canvas_from_photo(photo, photo_options());
  {
    const std::lock_guard lock(mutex_);
    // The stage may have given up while the photo was being located.
    if (!round_) throw NoCanvasRequested("no job is waiting for a canvas photo");
    photo_ = located;
  }
  arrived_.notify_all();
  return located;
}

std::optional<LocatedCanvasPhoto> CanvasInbox::take(std::chrono::milliseconds wait) {
  std::unique_lock lock(mutex_);
  arrived_.wait_for(lock, wait, [this] { return photo_.has_value(); });
  std::optional<LocatedCanvasPhoto> out;
  std::swap(out, photo_);
  return out;
}

}  // namespace easel::pipeline
