#pragma once
// Project-made colour test data: a camera whose response differs from sRGB (channel crosstalk,
// white-balance gains, flare and a tone curve that is not sRGB's), and a chart photographed by it.

#include <opencv2/core.hpp>

namespace easel::perception::testing {

struct ColourCast {
  cv::Matx33d mix = cv::Matx33d::eye();  ///< linear RGB crosstalk (rows: output channel)
  cv::Vec3d gain{1.0, 1.0, 1.0};         ///< per-channel gain after the mix (RGB)
  double flare = 0.0;                    ///< added to every linear channel
  double gamma = 2.2;                    ///< the camera encodes v^(1/gamma)
};

/// A warm cast with a 2.0 tone curve.
[[nodiscard]] ColourCast warm_cast();
/// A cool cast with different crosstalk, flare and a 2.6 tone curve.
[[nodiscard]] ColourCast cool_cast();

/// What the camera records for an sRGB scene (8-bit BGR in and out).
[[nodiscard]] cv::Mat apply_cast(const cv::Mat& bgr, const ColourCast& cast);

/// `content` (8-bit BGR) placed by a perspective warp onto a grey `size` scene with the given
/// corners (TL, TR, BR, BL), then blurred by `blur_sigma`, cast, and given Gaussian noise of
/// `noise_sigma` levels (seeded).
[[nodiscard]] cv::Mat photograph(const cv::Mat& content, cv::Size size,
                                 const std::array<cv::Point2f, 4>& corners, const ColourCast& cast,
                                 double blur_sigma, double noise_sigma, unsigned seed);

}  // namespace easel::perception::testing
