#pragma once
// Colour calibration from a photographed 24-patch ColorChecker Classic (Macbeth) chart.
//
// Detection is OpenCV contrib's `mcc` (cv::mcc::CCheckerDetector, MCC24); the fit is its
// `ccm::ColorCorrectionModel`, which minimises CIEDE2000 over the patches. The saved model is the
// part of the ccm model that is needed to apply it — a linearising gamma and a 3×3 or 4×3 matrix in
// linear RGB — because ccm itself cannot be saved or rebuilt from a matrix.
//
// Applying a model: camera value v ∈ [0, 1] (RGB) → sign(v)·|v|^gamma → [r g b 1]·M (linear sRGB)
// → sRGB companding → 8 bits. The ΔE figures are CIEDE2000 (colour_space.hpp, D65) between the
// chart's published sRGB values and the measured (before) or corrected (after) patch means.

#include <array>
#include <filesystem>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>

namespace easel::perception {

/// The 24 patches of the ColorChecker Classic as published sRGB (D65) values, 8-bit RGB, in chart
/// order: row-major from "dark skin" (top left, with the chart's neutral row at the bottom) to
/// "black".
[[nodiscard]] const std::array<cv::Vec3b, 24>& colorchecker_classic_srgb();

/// A chart the project can print or photograph synthetically: 6 × 4 patches of `patch_px` on a
/// near-black card, gaps of a fifth of a patch, a border of a third. 8-bit BGR.
[[nodiscard]] cv::Mat draw_colour_chart(int patch_px = 100);

/// Thrown when no chart can be measured; the message says whether none was found or the one found
/// is partly outside the frame.
class ColourChartNotFound : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ColourChartDetectOptions {
  /// Refuse a chart whose outline comes closer than this to the image border (px): mcc still
  /// reports a chart cut by the border, with patch means taken partly from outside the picture.
  double min_border_distance_px = 2.0;
  /// Refuse a detection whose patches are not uniform: the largest per-channel standard deviation
  /// inside a patch (0..255) above this means the patch grid is misplaced.
  double max_patch_stddev = 25.0;
};

struct ColourChartMeasurement {
  std::array<cv::Vec3d, 24> rgb;          ///< patch means, RGB 0..255, chart order
  std::array<double, 24> stddev{};        ///< largest per-channel standard deviation per patch
  std::array<cv::Point2f, 4> outline_px;  ///< the chart's corners in the image (mcc's box)
};

/// Finds one MCC24 chart in an 8-bit BGR image and measures its patches. Throws
/// ColourChartNotFound when there is none or it is partly out of frame; std::invalid_argument for
/// an empty or non-BGR image or bad options.
[[nodiscard]] ColourChartMeasurement detect_colour_chart(
    const cv::Mat& bgr, const ColourChartDetectOptions& options = {});

/// Camera RGB → sRGB: see the header comment. `matrix` rows multiply (r, g, b, 1); the last row is
/// zero for a linear (3×3) model.
struct ColourModel {
  double gamma = 2.2;
  cv::Matx43d matrix{1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  /// Throws std::invalid_argument naming the field (gamma outside [0.2, 5], non-finite matrix).
  void validate() const;
};

struct ColourFitOptions {
  /// A 4×3 (affine) model also absorbs flare and a black offset; 3×3 keeps black at black.
  bool affine = true;
  /// The linearising gamma is not known for a camera, so ccm is fitted at each gamma of this grid
  /// and the one with the lowest CIEDE2000 loss is kept.
  double gamma_min = 1.4;
  double gamma_max = 3.0;
  double gamma_step = 0.1;
  /// Patches with a channel above this (0..1) are left out of the fit (clipped highlights).
  double saturation_threshold = 0.98;
};

struct ColourDeltaE {
  double mean = 0.0;
  double max = 0.0;
};

struct ColourCalibration {
  ColourModel model;
  ColourDeltaE before;  ///< measured patches against the reference
  ColourDeltaE after;   ///< corrected patches against the reference
  std::array<double, 24> delta_e_after{};
  std::array<cv::Point2f, 4> outline_px;  ///< from the measurement (zero when fitted directly)
};

/// Fits a model to measured patch means (RGB 0..255, chart order). Throws std::invalid_argument for
/// bad options or non-finite measurements.
[[nodiscard]] ColourCalibration fit_colour_model(const std::array<cv::Vec3d, 24>& measured_rgb,
                                                 const ColourFitOptions& options = {});

/// detect_colour_chart then fit_colour_model.
[[nodiscard]] ColourCalibration calibrate_colour(const cv::Mat& bgr,
                                                 const ColourChartDetectOptions& detect = {},
                                                 const ColourFitOptions& fit = {});

/// The corrected image (8-bit BGR in, 8-bit BGR out, saturated).
[[nodiscard]] cv::Mat apply_colour_model(const cv::Mat& bgr8, const ColourModel& model);
/// One colour, BGR 0..255 in and out (not rounded or saturated).
[[nodiscard]] cv::Vec3d apply_colour_model(const cv::Vec3d& bgr, const ColourModel& model);

/// OpenCV FileStorage YAML: the model, and the ΔE figures and chart outline so that a file says
/// how good it was.
[[nodiscard]] std::string format_colour_calibration(const ColourCalibration& calibration);
void write_colour_calibration(const std::filesystem::path& path,
                              const ColourCalibration& calibration);
/// Parses untrusted text (checked before OpenCV sees it). Throws std::invalid_argument
/// ("colour calibration: ...") naming the missing or malformed field.
[[nodiscard]] ColourCalibration parse_colour_calibration(const std::string& text);
[[nodiscard]] ColourCalibration read_colour_calibration(const std::filesystem::path& path);

}  // namespace easel::perception
