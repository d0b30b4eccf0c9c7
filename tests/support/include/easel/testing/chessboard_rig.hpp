#pragma once
// A rendered stereo rig for calibration tests: pinhole cameras without distortion looking at a
// 9×6-corner chessboard in random poses, rendered at twice the resolution and averaged down so
// edges are anti-aliased like a real sensor's. Header-only; the includer links OpenCV.

#include <cmath>
#include <cstdint>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace easel::testing::chessboard {

// A rendered stereo rig: pinhole cameras without distortion, the right one `baseline` to the right
// of the left one and turned slightly, looking at a 9×6-corner chessboard in several poses.
struct Rig {
  cv::Size size{640, 480};
  double focal = 520.0;
  double baseline = 0.07;
  cv::Matx33d K() const { return {focal, 0, 319.5, 0, focal, 239.5, 0, 0, 1}; }
  cv::Matx33d R() const {
    cv::Matx33d r;
    cv::Rodrigues(cv::Vec3d(0.004, -0.02, 0.003), r);
    return r;
  }
  // x_right = R · x_left + T, with the right camera centre at (baseline, 0, 0) in the left frame.
  cv::Vec3d T() const { return -(R() * cv::Vec3d(baseline, 0, 0)); }
};

inline constexpr double kSquare = 0.025;
inline const cv::Size kCorners(9, 6);

// The board texture: 10×7 squares plus a one-square white margin, `ppm` pixels per metre; texture
// pixel (u, v) has its centre at board point ((u + 0.5) / ppm − 2·square, (v + 0.5) / ppm −
// 2·square).
inline cv::Mat board_texture(double ppm) {
  const int w = static_cast<int>(12 * kSquare * ppm);
  const int h = static_cast<int>(9 * kSquare * ppm);
  cv::Mat t(h, w, CV_8U, cv::Scalar(255));
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const double x = (u + 0.5) / ppm - 2 * kSquare;
      const double y = (v + 0.5) / ppm - 2 * kSquare;
      const int i = static_cast<int>(std::floor(x / kSquare));
      const int j = static_cast<int>(std::floor(y / kSquare));
      if (i >= -1 && i <= 8 && j >= -1 && j <= 5 && ((i + j) & 1) == 0)
        t.at<unsigned char>(v, u) = 0;
    }
  }
  return t;
}

// Renders at twice the resolution and averages down, so edges are anti-aliased like a real
// sensor's.
inline cv::Mat render_view(const cv::Mat& texture, double ppm, const cv::Matx33d& K,
                           const cv::Matx33d& R, const cv::Vec3d& t, cv::Size size) {
  const cv::Matx33d up(2, 0, 0.5, 0, 2, 0.5, 0, 0, 1);
  const cv::Matx33d board_from_texture(1 / ppm, 0, 0.5 / ppm - 2 * kSquare, 0, 1 / ppm,
                                       0.5 / ppm - 2 * kSquare, 0, 0, 1);
  const cv::Matx33d plane(R(0, 0), R(0, 1), t[0], R(1, 0), R(1, 1), t[1], R(2, 0), R(2, 1), t[2]);
  const cv::Matx33d H = up * K * plane * board_from_texture;
  cv::Mat big;
  cv::warpPerspective(texture, big, cv::Mat(H), {size.width * 2, size.height * 2}, cv::INTER_LINEAR,
                      cv::BORDER_CONSTANT, cv::Scalar(110));
  cv::Mat view;
  cv::resize(big, view, size, 0, 0, cv::INTER_AREA);
  cv::Mat bgr;
  cv::cvtColor(view, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

inline bool corners_inside(const cv::Matx33d& K, const cv::Matx33d& R, const cv::Vec3d& t,
                           cv::Size size) {
  for (const double x : {-2 * kSquare, 10 * kSquare}) {
    for (const double y : {-2 * kSquare, 7 * kSquare}) {
      const cv::Vec3d p = K * (R * cv::Vec3d(x, y, 0) + t);
      const double u = p[0] / p[2], v = p[1] / p[2];
      if (p[2] <= 0 || u < 8 || v < 8 || u > size.width - 8 || v > size.height - 8) return false;
    }
  }
  return true;
}

inline void render_pairs(const Rig& rig, int count, std::vector<cv::Mat>& lefts,
                         std::vector<cv::Mat>& rights, std::uint64_t seed = 20261213) {
  const double ppm = 2400.0;  // ~ 3 texture pixels per rendered (2×) pixel at the nearest pose
  const cv::Mat texture = board_texture(ppm);
  cv::RNG rng(seed);
  while (static_cast<int>(lefts.size()) < count) {
    cv::Matx33d Rb;
    cv::Rodrigues(
        cv::Vec3d(rng.uniform(-0.45, 0.45), rng.uniform(-0.45, 0.45), rng.uniform(-0.3, 0.3)), Rb);
    const double z = rng.uniform(0.45, 0.75);
    const cv::Vec3d centre_offset = Rb * cv::Vec3d(4 * kSquare, 2.5 * kSquare, 0);
    const cv::Vec3d t =
        cv::Vec3d(rng.uniform(-0.05, 0.08), rng.uniform(-0.04, 0.04), z) - centre_offset;
    const cv::Matx33d Rr = rig.R() * Rb;
    const cv::Vec3d tr = rig.R() * t + rig.T();
    if (!corners_inside(rig.K(), Rb, t, rig.size) || !corners_inside(rig.K(), Rr, tr, rig.size)) {
      continue;
    }
    lefts.push_back(render_view(texture, ppm, rig.K(), Rb, t, rig.size));
    rights.push_back(render_view(texture, ppm, rig.K(), Rr, tr, rig.size));
  }
}

}  // namespace easel::testing::chessboard
