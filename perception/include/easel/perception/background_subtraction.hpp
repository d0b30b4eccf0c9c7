#pragma once
// 3D background subtraction: the object is what came nearer than the empty scene (ALGORITHMS.md
// §2.2).
//
//   F(p) = valid(D_t) ∧ [ (v_b ≥ v_min ∧ D_t − D_b > margin) ∨ (v_b < v_min ∧ D_t ∈ gate) ]
//          ∨ (colour cue: ¬valid(D_t) ∧ ΔE76(scene, background) > min_delta_e)
//   with the disparity evidence vetoed where ΔE76(scene, background) < veto_delta_e (colour veto),
//
// then speckle clean-up (opening, closing), components of at least min_component_fraction of the
// image, and optionally their holes filled. D_b is the per-pixel median over one or more
// empty-scene disparities, v_b the fraction of them in which the pixel was valid.

#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>
#include <vector>

#include "easel/perception/disparity.hpp"

namespace easel::perception {

/// The empty scene as seen by the stereo matcher.
struct BackgroundModel {
  cv::Mat
      disparity;  ///< CV_32F median of the valid disparities; kInvalidDisparity where never valid
  cv::Mat validity;  ///< CV_32F fraction of frames in which the pixel was valid, in [0, 1]
  int frames = 0;
};

/// Throws std::invalid_argument when `frames` is empty, a frame is empty or the sizes differ.
[[nodiscard]] BackgroundModel build_background_model(const std::vector<DisparityMap>& frames);

/// Disparities accepted for pixels the background never saw (a workspace depth gate in disparity).
struct DisparityGate {
  float min_disparity = 0.F;
  float max_disparity = 1e9F;
};

/// The gate for depths in [z_min, z_max] (the calibration's length unit) from the rectified Q
/// matrix: d = f·B / Z. Throws std::invalid_argument for a bad Q or range.
[[nodiscard]] DisparityGate disparity_gate_from_depth(const cv::Mat& Q, double z_min, double z_max);

struct BackgroundSubtractionOptions {
  float margin = 1.5F;                   ///< τ_d: pixels of disparity "nearer than the background"
  double min_background_validity = 0.5;  ///< v_min: below it the background counts as unseen
  /// Gate for unseen-background pixels. Unset: nearer than the 99th percentile of the background's
  /// valid disparities plus `margin` (an object in front of everything the background shows).
  std::optional<DisparityGate> unseen_gate;
  bool colour_cue = true;     ///< use the colour difference where the scene disparity is invalid
  double min_delta_e = 15.0;  ///< ΔE76 above which an invalid-disparity pixel counts as changed
  /// Drop disparity evidence where the scene looks like the empty scene (ΔE76 < veto_delta_e): the
  /// matcher's foreground fattening puts "near" disparities on background pixels next to the
  /// object, and those pixels still show the background's colour. Needs the images, as the colour
  /// cue does.
  bool colour_veto = true;
  double veto_delta_e = 6.0;
  int open_iterations = 1;               ///< 3×3 openings: remove isolated speckles
  int close_iterations = 2;              ///< 3×3 closings: bridge cracks between foreground pieces
  double min_component_fraction = 0.01;  ///< A_min as a fraction of the image area
  bool fill_holes = false;               ///< fill background regions enclosed by a kept component
};

/// Throws std::invalid_argument naming the first bad field.
void validate(const BackgroundSubtractionOptions& options);

/// CIE76 ΔE between the scene and the empty scene per pixel (CV_32F), from colour_space.hpp's
/// float Lab. Both CV_8UC3 of the same size; throws std::invalid_argument naming the input
/// otherwise.
[[nodiscard]] cv::Mat colour_change(const cv::Mat& scene_bgr, const cv::Mat& background_bgr);

/// Thrown when nothing survives: no pixel was nearer than the background (or every candidate was a
/// speckle below min_component_fraction). An empty rough mask is never returned.
class NoForegroundError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct BackgroundSubtractionResult {
  cv::Mat mask;  ///< CV_8U, 255 = foreground
  /// CV_8U, 255 where the scene's disparity agrees with the empty scene's: valid in both (the
  /// background seen in at least min_background_validity of its frames) and within `margin`. What
  /// the trimap needs to trust a pixel that also looks unchanged (TrimapOptions).
  cv::Mat background_depth;
  /// CV_8U, 255 where the scene's disparity is valid and says "in front": nearer than the empty
  /// scene's by more than `margin`, or inside the unseen-background gate (before the colour veto).
  /// The trimap's mirror rule needs this positive evidence (TrimapOptions::changed_delta_e).
  cv::Mat foreground_depth;
  int pixels_nearer = 0;  ///< evidence from the disparity margin
  int pixels_gated = 0;   ///< evidence from the unseen-background gate
  int pixels_colour = 0;  ///< evidence from the colour cue
  int pixels_vetoed = 0;  ///< disparity evidence dropped by the colour veto
  int components_kept = 0;
  DisparityGate gate_used;
  [[nodiscard]] double foreground_fraction() const;
};

/// `scene_bgr` and `background_bgr` (CV_8UC3, same size) are needed only for the colour cue and may
/// be empty when it is off. Throws std::invalid_argument for bad inputs, including a scene
/// disparity that is invalid everywhere, and NoForegroundError when nothing is found.
[[nodiscard]] BackgroundSubtractionResult subtract_background(
    const DisparityMap& scene, const BackgroundModel& background, const cv::Mat& scene_bgr,
    const cv::Mat& background_bgr, const BackgroundSubtractionOptions& options = {});

}  // namespace easel::perception
