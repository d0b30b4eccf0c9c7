#pragma once
// Project-made colour test data: a camera whose response differs from sRGB (channel crosstalk,
// white-balance gains, flare and a tone curve that is not sRGB's), and pictures photographed by it.
// Header-only, shared by the perception, CLI and server tests.

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace easel::testing {

struct ColourCast {
  cv::Matx33d mix = cv::Matx33d::eye();  ///< linear RGB crosstalk (rows: output channel)
  cv::Vec3d gain{1.0, 1.0, 1.0};         ///< per-channel gain after the mix (RGB)
  double flare = 0.0;                    ///< added to every linear channel
  double gamma = 2.2;                    ///< the camera encodes v^(1/gamma)
};

/// warm_cast: a warm cast with a 2.0 tone curve. cool_cast: a cool one with different crosstalk,
/// flare and a 2.6 tone curve. apply_cast: what the camera records for an sRGB scene (8-bit BGR in
/// and out). photograph: `content` placed by a perspective warp onto a grey `size` scene at the
/// given corners (TL, TR, BR, BL), blurred by `blur_sigma`, cast, and given Gaussian noise of
/// `noise_sigma` levels (seeded).

inline ColourCast warm_cast() {
  ColourCast c;
  c.mix = cv::Matx33d(0.85, 0.12, 0.03, 0.05, 0.80, 0.15, 0.02, 0.10, 0.88);
  c.gain = {1.15, 0.95, 0.65};
  c.gamma = 2.0;
  return c;
}

inline ColourCast cool_cast() {
  ColourCast c;
  c.mix = cv::Matx33d(0.78, 0.17, 0.05, 0.10, 0.84, 0.06, 0.00, 0.20, 0.80);
  c.gain = {0.70, 0.92, 1.10};
  c.flare = 0.01;
  c.gamma = 2.6;
  return c;
}

inline cv::Mat apply_cast(const cv::Mat& bgr, const ColourCast& cast) {
  std::array<double, 256> lin{};
  for (int v = 0; v < 256; ++v) {
    const double s = v / 255.0;
    lin[static_cast<std::size_t>(v)] =
        s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
  }
  cv::Mat out(bgr.size(), CV_8UC3);
  for (int r = 0; r < bgr.rows; ++r) {
    for (int c = 0; c < bgr.cols; ++c) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(r, c);
      const cv::Vec3d rgb(lin[p[2]], lin[p[1]], lin[p[0]]);
      const cv::Vec3d mixed = cast.mix * rgb;
      cv::Vec3b q;
      for (int k = 0; k < 3; ++k) {
        const double v = std::clamp(mixed[k] * cast.gain[k] + cast.flare, 0.0, 1.0);
        q[2 - k] = cv::saturate_cast<uchar>(255.0 * std::pow(v, 1.0 / cast.gamma));
      }
      out.at<cv::Vec3b>(r, c) = q;
    }
  }
  return out;
}

inline cv::Mat photograph(const cv::Mat& content, cv::Size size,
                          const std::array<cv::Point2f, 4>& corners, const ColourCast& cast,
                          double blur_sigma, double noise_sigma, unsigned seed) {
  cv::Mat scene(size, CV_8UC3, cv::Scalar(150, 155, 160));
  const float w = static_cast<float>(content.cols);
  const float h = static_cast<float>(content.rows);
  const std::array<cv::Point2f, 4> from{{{0, 0}, {w, 0}, {w, h}, {0, h}}};
  const cv::Mat H = cv::getPerspectiveTransform(from.data(), corners.data());
  cv::warpPerspective(content, scene, H, size, cv::INTER_AREA, cv::BORDER_TRANSPARENT);
  if (blur_sigma > 0) cv::GaussianBlur(scene, scene, cv::Size(), blur_sigma);
  cv::Mat cast_image = apply_cast(scene, cast);
  cv::Mat noisy;
  cast_image.convertTo(noisy, CV_32FC3);
  cv::Mat noise(size, CV_32FC3);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, noise_sigma);
  noisy += noise;
  noisy.convertTo(cast_image, CV_8UC3);
  return cast_image;
}

}  // namespace easel::testing
