#pragma once
// A real canvas as the feedback loop sees it: a photo (from a canvas camera, or posted to the job
// through the API) located by the four ArUco markers at the canvas corners, rectified to the canvas
// frame and colour-corrected against the markers' printed white and black. It is the perception
// code the simulator's canvas camera runs (perception::locate_canvas, rectify_canvas), so a posted
// photo of the simulated canvas and the simulator's own camera give the feedback loop the same
// kind of image.

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "easel/perception/canvas_markers.hpp"
#include "easel/perception/colour_calibration.hpp"

namespace easel::pipeline {

/// Where an arm's feedback rounds get the canvas from.
enum class CanvasSource {
  none,      ///< nowhere: the open-loop plan only
  rendered,  ///< the simulator's canvas camera
  camera,    ///< a canvas camera (robot::Camera, `easel serve --canvas-camera URI`)
  posted,    ///< photos posted to the job (POST /v1/jobs/{id}/canvas); the job awaits each one
};
[[nodiscard]] const char* to_string(CanvasSource source);
/// "none", "rendered", "camera" or "posted". Throws std::invalid_argument naming the value.
[[nodiscard]] CanvasSource canvas_source_from_string(const std::string& name);

/// The canvas as the arm sees it: 8-bit BGR, row 0 at the canvas's top edge, x along its width.
struct CanvasView {
  cv::Mat bgr;
  double px_per_mm = 0.0;
};

struct CanvasPhotoOptions {
  perception::CanvasMarkerLayout layout;  ///< with the studio's canvas size
  double px_per_mm = 2.0;                 ///< of the rectified view
  /// Smaller photos are refused: the markers' cells must span a few pixels for the 1 mm figure.
  int min_width = 320;
  int min_height = 240;
  /// The camera's colour correction from a ColorChecker calibration (perception/
  /// colour_calibration.hpp), applied before the markers' white/black correction so the photo and
  /// the target are compared in the same colour space; none = the markers' correction alone.
  std::optional<perception::ColourModel> colour_model = std::nullopt;
};

struct LocatedCanvasPhoto {
  CanvasView view;  ///< rectified and colour-corrected
  cv::Mat photo;    ///< as taken
  double reprojection_rms_px = 0.0;
};

/// Thrown for a photo the feedback loop cannot use before it is located: empty, not 8-bit BGR or
/// gray, or smaller than the minimum (the message names it).
class CanvasPhotoError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Locates, rectifies and colour-corrects. Throws CanvasPhotoError, and perception::CanvasNotFound
/// when a marker is not seen (the message names the missing ids and the ids it saw).
[[nodiscard]] LocatedCanvasPhoto canvas_from_photo(const cv::Mat& photo,
                                                   const CanvasPhotoOptions& options);

/// Thrown by CanvasInbox::offer when no job waits for a photo.
class NoCanvasRequested : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// The posted photos for the job that waits: the paint stage opens the inbox for a round and
/// takes the photo; the server offers photos from its I/O threads. A photo is located on the
/// offering thread, so a photo without markers is refused to the one who sent it.
class CanvasInbox {
 public:
  explicit CanvasInbox(CanvasPhotoOptions options)
      : options_(std::move(options)), colour_model_(options_.colour_model) {}

  /// The layout and limits; colour_model is the one given at construction (see photo_options()).
  [[nodiscard]] const CanvasPhotoOptions& options() const { return options_; }
  /// The options photos are located with now: options() with the colour model last set.
  [[nodiscard]] CanvasPhotoOptions photo_options() const;
  /// Colour-corrects photos located from now on (a new colour calibration); none = markers only.
  void set_colour_model(std::optional<perception::ColourModel> model);
  /// The paint stage waits for the photo of `round` from now on (drops any older photo).
  void open(int round);
  /// It no longer waits; a photo offered later is refused.
  void close();
  /// The round waited for, when one is.
  [[nodiscard]] std::optional<int> waiting_for() const;
  /// canvas_from_photo, then hands the photo to the waiting stage (a second photo before it was
  /// taken replaces the first). Throws NoCanvasRequested, or what canvas_from_photo throws.
  LocatedCanvasPhoto offer(const cv::Mat& photo);
  /// Waits up to `wait` for an offered photo of the open round.
  [[nodiscard]] std::optional<LocatedCanvasPhoto> take(std::chrono::milliseconds wait);

 private:
  CanvasPhotoOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable arrived_;
  std::optional<int> round_;
  std::optional<LocatedCanvasPhoto> photo_;
  std::optional<perception::ColourModel> colour_model_;  // guarded by mutex_
};

}  // namespace easel::pipeline
