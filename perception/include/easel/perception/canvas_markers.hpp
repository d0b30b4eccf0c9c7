#pragma once
// Finding the canvas in a photo by four ArUco markers just outside its corners (OpenCV contrib
// `aruco`), and rectifying the photo to the canvas frame.
//
// Canvas frame: origin at the canvas's top-left corner, x to the picture's right, y down the
// picture, millimetres; the canvas covers [0, width] × [0, height]. The markers lie in the canvas
// plane, each with its inner corner `gap_mm` diagonally outside its canvas corner, printed as a
// black ArUco marker on a white square `margin_mm` wider on every side (the quiet zone the detector
// needs, and the white reference for the photometric correction).
//
// Photometry: each marker's white margin and black border are measured in the photo; rectification
// can map them back to the printed white (255) and black (0), per channel, bilinearly interpolated
// between the four markers. That undoes a global colour cast and smooth shading across the canvas.

#include <array>
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "easel/perception/colour_calibration.hpp"

namespace easel::perception {

/// Corner order everywhere: top-left, top-right, bottom-right, bottom-left (the canvas's, and
/// within a marker ArUco's own, which is the same when the marker is upright in the canvas).
enum class CanvasCorner { top_left = 0, top_right = 1, bottom_right = 2, bottom_left = 3 };

struct CanvasMarkerLayout {
  /// A cv::aruco::PREDEFINED_DICTIONARY_NAME; the default is DICT_4X4_50 (large cells, so the
  /// markers read from far away and obliquely).
  int dictionary = 0;
  std::array<int, 4> marker_ids{0, 1, 2, 3};  ///< by CanvasCorner
  double marker_size_mm = 40.0;               ///< side of the black marker
  double gap_mm = 12.0;  ///< from the canvas corner to the marker's nearest corner, along x and y
  /// White quiet zone around each marker (≤ gap_mm). At least a cell and a half: ArUco drops the
  /// nearer of two candidate squares closer than 5 % of the perimeter, and the tile's own edge on
  /// a dark table is such a candidate.
  double margin_mm = 10.0;
  double canvas_width_mm = 400.0;
  double canvas_height_mm = 300.0;

  /// The marker's four corners in canvas mm (ArUco order: its top-left, top-right, bottom-right,
  /// bottom-left).
  [[nodiscard]] std::array<cv::Point2d, 4> marker_corners_mm(CanvasCorner corner) const;
  /// The white tile (marker + margin) as [x0, y0, x1, y1] in canvas mm.
  [[nodiscard]] cv::Rect2d tile_mm(CanvasCorner corner) const;
  /// Throws std::invalid_argument naming the field (sizes, margin > gap, duplicate or out-of-range
  /// ids, unknown dictionary).
  void validate() const;
};

/// The marker with its white margin, 8-bit BGR, `px_per_mm` (≥ 1) pixels per mm, row 0 at the
/// tile's top (canvas y smallest). What the simulator textures onto its marker quads.
[[nodiscard]] cv::Mat draw_marker_tile(const CanvasMarkerLayout& layout, CanvasCorner corner,
                                       double px_per_mm);

/// A printable sheet: the canvas (white, or `canvas_bgr` resized onto it) with the four tiles
/// around it, on white. Returns the image and where the canvas origin lands in it (px).
struct PrintableCanvas {
  cv::Mat bgr;
  cv::Point2d canvas_origin_px;
  double px_per_mm = 0.0;
};
[[nodiscard]] PrintableCanvas draw_canvas_with_markers(const CanvasMarkerLayout& layout,
                                                       double px_per_mm,
                                                       const cv::Mat& canvas_bgr = {});

/// A pinhole camera for the pose estimate: K (3×3) and distortion (OpenCV order, may be empty).
struct CameraModel {
  cv::Matx33d K = cv::Matx33d::eye();
  std::vector<double> distortion;
};

struct CanvasLocateOptions {
  CanvasMarkerLayout layout;
  /// Sub-pixel corner refinement (cv::aruco::CORNER_REFINE_SUBPIX). Needed for the 1 mm figure.
  bool refine_corners = true;
  /// A location whose 16 marker corners reproject worse than this (px RMS, through the fitted
  /// homography) is refused as a wrong detection.
  double max_reprojection_rms_px = 2.0;
};

/// Per-channel black and white levels of one marker as the photo shows them (BGR, 0..255).
struct MarkerLevels {
  cv::Vec3d black, white;
};

struct CanvasPose {
  cv::Matx33d R_camera_canvas;   ///< canvas axes in the camera frame
  cv::Vec3d t_camera_canvas_mm;  ///< canvas origin in the camera frame, mm
  double reprojection_rms_px = 0.0;
};

struct CanvasLocation {
  cv::Matx33d image_to_canvas;  ///< homography: image px → canvas mm
  cv::Matx33d canvas_to_image;  ///< its inverse
  std::array<cv::Point2d, 4>
      canvas_corners_px;  ///< the canvas corners in the image (by CanvasCorner)
  std::array<std::array<cv::Point2d, 4>, 4> marker_corners_px;  ///< by CanvasCorner, ArUco order
  std::array<MarkerLevels, 4> levels;                           ///< by CanvasCorner
  double reprojection_rms_px = 0.0;  ///< marker corners through the homography
  std::optional<CanvasPose> pose;    ///< when intrinsics were given (cv::solvePnP, planar)
};

/// Thrown when the canvas cannot be located in the image; the message names the marker ids (and
/// corners) that were not found, or why the fit was refused.
class CanvasNotFound : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Detects the four markers and fits the image→canvas homography to their 16 corners. With a
/// camera model, also the canvas pose. `image` is 8-bit gray or BGR. Throws CanvasNotFound when a
/// marker is missing or the fit is inconsistent; std::invalid_argument for an empty image or bad
/// options.
[[nodiscard]] CanvasLocation locate_canvas(const cv::Mat& image, const CanvasLocateOptions& options,
                                           const std::optional<CameraModel>& camera = std::nullopt);

/// How the light falls across the canvas: a photo of the blank canvas, rectified without
/// photometric correction, in linear light. A lamp's fall-off and the lens's vignetting are not
/// bilinear between the four markers (the simulated studio's headlight left the paints in the
/// canvas's middle 6 % too bright in linear light, 1.6 ΔE76); dividing by the blank canvas removes
/// them, as a flat field does for any camera. Make one with flat_field_from_blank().
struct FlatField {
  cv::Mat linear;                            ///< CV_32FC3 (BGR), the blank canvas, canvas frame
  std::array<MarkerLevels, 4> levels;        ///< the marker levels of that photo (for exposure)
  cv::Vec3d paper_bgr{255.0, 255.0, 255.0};  ///< what the blank canvas really is
};

struct RectifyCanvasOptions {
  double px_per_mm = 2.0;  ///< output resolution; pixel (i, j) is centred at ((j+½)/s, (i+½)/s) mm
  /// Map each marker's measured black/white back to 0/255 per channel (see the header comment).
  bool photometric = true;
  /// A camera colour model (colour_calibration.hpp) applied to the rectified camera values before
  /// the photometric correction, so that the canvas comes out in sRGB like the target it is
  /// compared with. The marker levels are mapped through it too, so the photometric correction
  /// then only removes what changed since the chart was photographed (shading, a dimmer lamp).
  /// None: the camera's own colours, as before.
  std::optional<ColourModel> colour_model = std::nullopt;
  /// With `photometric`: divide by this blank canvas (same px_per_mm and layout) instead of
  /// interpolating the marker levels, the markers only scaling for a change of exposure since.
  std::optional<FlatField> flat_field = std::nullopt;
};

/// The blank canvas of `photo` (same light as the photos it will correct) as a flat field at
/// `options.px_per_mm` (its colour model applied; `photometric` and `flat_field` are not used).
/// `paper_bgr` is the blank canvas's true colour. Throws std::invalid_argument for a bad image.
[[nodiscard]] FlatField flat_field_from_blank(const cv::Mat& photo, const CanvasLocation& location,
                                              const CanvasMarkerLayout& layout,
                                              const RectifyCanvasOptions& options = {},
                                              const cv::Vec3d& paper_bgr = {255.0, 255.0, 255.0});

/// The canvas in its own frame, width_mm × height_mm at px_per_mm, 8-bit BGR (bilinear).
[[nodiscard]] cv::Mat rectify_canvas(const cv::Mat& image, const CanvasLocation& location,
                                     const CanvasMarkerLayout& layout,
                                     const RectifyCanvasOptions& options = {});

/// Where a canvas photo lacks the target's paint: ΔE76 above `delta_e` after a Gaussian blur of
/// `blur_sigma` px on both (so that a pixel of misregistration is not "missing"). 8-bit BGR images
/// of one size in, a 0/255 mask out.
[[nodiscard]] cv::Mat missing_paint_mask(const cv::Mat& target, const cv::Mat& canvas,
                                         double delta_e = 15.0, double blur_sigma = 1.5);

/// Intersection over union of two 0/non-zero masks (0 when both are empty).
[[nodiscard]] double mask_iou(const cv::Mat& a, const cv::Mat& b);

}  // namespace easel::perception
