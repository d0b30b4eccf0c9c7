#pragma once
// Foreground from depth alone, for a stereo pair without an empty-scene pair: the support surfaces
// (table, wall) are found as planes in the disparity map and the object is what stands in front of
// all of them.
//
// A plane in space, seen by a rectified pair, is an affine function of the pixel in disparity:
// d = a·x + b·y + c (d = f·B/Z with X, Y linear in x·Z, y·Z). So the planes are fitted where the
// matcher's noise is roughly constant, in disparity pixels, and no calibration is needed. A plane
// counts as a support when it holds a substantial share of the valid pixels and little is seen
// behind it compared with what lies on it (nothing shows through a table or a wall; the front face
// of a book, by contrast, has the table and the wall behind it). A pixel is in front of a plane
// when its disparity exceeds the plane's there by `margin` — also where the plane's ray never meets
// it (d_plane ≤ 0: above the horizon for a table), since every point on such a ray is on the
// camera's side.
//
// The evidence is cleaned like 3D background subtraction's (openings, closings) and the nearest
// substantial component is kept, with any other substantial component at a comparable depth.

#include <cstdint>
#include <optional>
#include <vector>

#include "easel/perception/background_subtraction.hpp"
#include "easel/perception/disparity.hpp"

namespace easel::perception {

/// A support surface in disparity: d(x, y) = a·x + b·y + c, disparity pixels at pixel (x, y).
struct SupportPlane {
  double a = 0.0;
  double b = 0.0;
  double c = 0.0;
  double inlier_fraction = 0.0;  ///< of the valid pixels, within plane_tolerance of the plane
  double behind_fraction = 0.0;  ///< of the valid pixels, behind it (behind_depth_ratio)
  [[nodiscard]] double disparity_at(double x, double y) const { return a * x + b * y + c; }
};

struct DepthForegroundOptions {
  int max_planes = 3;                ///< support surfaces looked for (a table and one or two walls)
  float plane_tolerance = 1.0F;      ///< inlier band around a plane, disparity px
  double min_plane_fraction = 0.05;  ///< a support holds at least this share of the valid pixels
  /// The pixels seen behind a support, as a share of the support's own: at most this. Nothing is
  /// seen through a table or a wall, but the matcher's outliers are (a table's nearest rows, past
  /// num_disparities, come out as noise), so a strict zero would refuse real tables.
  double max_behind_ratio = 0.5;
  /// "Behind" a plane: farther than it by this share of its disparity (≈ of its depth) and by more
  /// than `margin`. Relative, so that a gently curved backdrop is not "seen through" at any image
  /// size, while the wall behind a book's face (half the face's disparity) is.
  double behind_depth_ratio = 0.1;
  float margin = 1.5F;          ///< in front of every support by more than this, disparity px
  int ransac_iterations = 400;  ///< plane hypotheses per support
  int sample_step = 4;          ///< the planes are fitted on every sample_step-th pixel per axis
  std::uint32_t seed = 1;       ///< the hypotheses' random draws: the result is reproducible
  /// Only disparities inside this gate count as foreground (a workspace depth range); unset = all.
  std::optional<DisparityGate> gate;
  int open_iterations = 1;               ///< 3×3 openings: remove isolated speckles
  int close_iterations = 2;              ///< 3×3 closings: bridge cracks between pieces
  double min_component_fraction = 0.01;  ///< a substantial component, as a share of the image
  /// Besides the nearest substantial component, keep those whose median disparity is at least this
  /// share of the nearest's (the parts of one object a crack separated). 1 = the nearest alone.
  double component_depth_ratio = 0.85;
  bool fill_holes = false;  ///< fill background regions enclosed by a kept component
  /// With the rectified pair: drop a pixel from the evidence when a support plane's disparity
  /// matches the two views there clearly better than the pixel's own. Block matching "fattens" a
  /// near object over the background next to it (the gaps between arms and body, a handle's hole);
  /// those pixels still show the support, and its plane predicts where the other view sees them.
  bool photometric_veto = true;
  int veto_window = 5;         ///< odd side of the window the match costs are averaged over
  double veto_ratio = 0.6;     ///< veto when cost(support) < veto_ratio · cost(own disparity)
  double veto_min_cost = 4.0;  ///< and the own disparity's cost is at least this (grey levels)
};

/// Throws std::invalid_argument naming the first bad field.
void validate(const DepthForegroundOptions& options);

struct DepthForegroundResult {
  cv::Mat mask;              ///< CV_8U, 255 = foreground
  cv::Mat support;           ///< CV_8U, 255 where the disparity lies on a support plane
  cv::Mat foreground_depth;  ///< CV_8U, 255 where valid and in front of every support (raw)
  std::vector<SupportPlane> planes;
  int pixels_in_front = 0;  ///< raw evidence, before the veto and the clean-up
  int pixels_vetoed = 0;    ///< evidence a support plane's disparity explained better
  int components_kept = 0;
  float nearest_disparity = 0.F;  ///< the median disparity of the nearest kept component
  [[nodiscard]] double foreground_fraction() const;
};

/// `left_bgr` and `right_bgr` are the rectified pair the map came from (CV_8UC3, the map's size),
/// needed by the photometric veto only: empty images turn it off. Throws std::invalid_argument for
/// an empty map, one invalid everywhere or a pair of the wrong size, and NoForegroundError when
/// nothing substantial stands in front of the supports.
[[nodiscard]] DepthForegroundResult find_foreground_from_depth(
    const DisparityMap& scene, const DepthForegroundOptions& options = {},
    const cv::Mat& left_bgr = {}, const cv::Mat& right_bgr = {});

/// A picture of the result: each support plane's pixels in its own colour, the mask white, the
/// pixels without a disparity black. CV_8UC3 of the map's size.
[[nodiscard]] cv::Mat render_support_planes(const DisparityMap& scene,
                                            const DepthForegroundResult& result);

}  // namespace easel::perception
