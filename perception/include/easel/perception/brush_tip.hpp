#pragma once
// Where the brush tip is, from the cameras (the paper's Section IV.B): segment the brush handle by
// its known colour, take the principal axis of its pixels (PCA), find the handle's lower end along
// that axis, and add the known handle-to-tip distance along the axis. With a calibrated stereo pair
// the handle's two ends are triangulated, so the tip is a 3D point in the left camera's frame.
//
// The bristles are not segmented: they change colour with paint and bend; the handle is rigid and
// of a known colour.

#include <opencv2/core.hpp>

#include "easel/perception/stereo_calibration.hpp"

namespace easel::perception {

struct BrushSegmentationOptions {
  /// The handle's colour, 0..1 linear rgb as in the URDF material. Only its chromaticity
  /// (r, g, b) / (r + g + b) is used, so shading does not matter.
  cv::Vec3d handle_rgb{0.62, 0.42, 0.22};
  /// Largest distance in chromaticity (each coordinate 0..1) of a handle pixel.
  double max_chromaticity_distance = 0.035;
  /// Darker pixels (mean of B, G, R, 0..255) carry no reliable chromaticity.
  double min_brightness = 30.0;
  /// Fewer handle pixels than this is "no brush in the image".
  int min_pixels = 80;
};

struct BrushTipOptions {
  BrushSegmentationOptions segmentation;
  /// Roughly where the brush points in the image (any length): the handle end on this side is
  /// its "lower" end, where the bristles start. Default: down the image.
  cv::Vec2d pointing_hint{0.0, 1.0};
  /// From the handle's end to the bristle tip along the axis (the default brush: 25 mm).
  double handle_to_tip_mm = 25.0;
  /// The handle's radius. The lowest point of its silhouette is a point of the end face's rim, not
  /// of the axis; seen at an angle that rim lies r·|cos θ| / sin θ (θ between the line of sight
  /// and the axis) beyond the end along the axis, and the stereo estimate is moved back by that.
  /// 0 turns the correction off.
  double handle_radius_mm = 6.0;
  /// Length of one calibration unit in mm (1000 for a calibration in metres).
  double calibration_unit_mm = 1000.0;
};

/// The handle in one image.
struct BrushHandle2D {
  cv::Mat mask;  ///< CV_8U 0/255: the largest connected handle-coloured region
  int pixels = 0;
  cv::Point2d centroid;
  cv::Vec2d axis;         ///< unit principal axis, pointing towards the tip (the hint's side)
  cv::Point2d end_px;     ///< the handle's end on the tip side, on the axis
  cv::Point2d start_px;   ///< the other end
  double width_px = 0.0;  ///< 4 σ across the axis (a solid bar's full width is √12 σ ≈ 3.5 σ)
};

/// Thrown when no brush handle is found (the message says how many handle pixels there were).
class BrushNotFound : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Segments the handle in an 8-bit BGR image and measures its axis by PCA. Throws BrushNotFound,
/// or std::invalid_argument for a bad image or options.
[[nodiscard]] BrushHandle2D detect_brush_handle(const cv::Mat& bgr, const BrushTipOptions& options);

/// The tip in one image: the handle end plus `tip_offset_px` along the axis (the image-space
/// version, when the offset in pixels is known).
[[nodiscard]] cv::Point2d brush_tip_px(const BrushHandle2D& handle, double tip_offset_px);

struct BrushTip3D {
  cv::Vec3d tip;              ///< in the left camera frame (unrectified), calibration units
  cv::Vec3d handle_end;       ///< same frame
  cv::Vec3d axis;             ///< unit, from the handle's end towards the tip
  BrushHandle2D left, right;  ///< in the rectified images
};

/// Rectifies the pair, detects the handle in both, triangulates its two ends (each end's row taken
/// as the mean of the two views, so both lie on one epipolar line) and adds the handle-to-tip
/// offset along the 3D axis. Throws BrushNotFound, or std::invalid_argument for images that do not
/// match the calibration.
[[nodiscard]] BrushTip3D locate_brush_tip(const cv::Mat& left_bgr, const cv::Mat& right_bgr,
                                          const StereoCalibration& calibration,
                                          const BrushTipOptions& options);

}  // namespace easel::perception
