#pragma once
// Colour spaces and colour differences shared by segmentation, colour reduction, planning and
// feedback.
//
// Lab is CIE L*a*b* with the D65 white point and sRGB companding, at true scale: L in [0, 100], a
// and b roughly in [-128, 128]: OpenCV's float conversion's formulas and constants, so ΔE values
// are comparable with the literature, but evaluated exactly rather than through OpenCV's tables
// (src/colour/lab_conversion.hpp has the why and the error bounds).

#include <opencv2/core.hpp>

namespace easel::perception {

struct Lab {
  float L = 0.F;
  float a = 0.F;
  float b = 0.F;
};

/// 8-bit BGR (CV_8UC3) to float Lab (CV_32FC3, true scale). Throws std::invalid_argument otherwise.
[[nodiscard]] cv::Mat bgr_to_lab(const cv::Mat& bgr8);

/// Float Lab (CV_32FC3) back to 8-bit BGR, values saturated to [0, 255].
[[nodiscard]] cv::Mat lab_to_bgr(const cv::Mat& lab32);

/// One sRGB colour (0..255 per channel) to Lab, and back (rounded and clamped).
[[nodiscard]] Lab srgb_to_lab(const cv::Vec3b& rgb);
[[nodiscard]] cv::Vec3b lab_to_srgb(const Lab& lab);

/// The sRGB transfer function, one channel in [0, 1]: encoded value to linear light, and back
/// (the input clamped to [0, 1]). Light adds and scales in linear values, not in encoded ones.
[[nodiscard]] double srgb_to_linear(double encoded);
[[nodiscard]] double linear_to_srgb(double linear);

/// CIE76 colour difference: Euclidean distance in Lab.
[[nodiscard]] double delta_e76(const Lab& x, const Lab& y);

/// CIEDE2000 colour difference (Sharma, Wu & Dalal 2005), with kL = kC = kH = 1.
[[nodiscard]] double delta_e2000(const Lab& x, const Lab& y);

}  // namespace easel::perception
