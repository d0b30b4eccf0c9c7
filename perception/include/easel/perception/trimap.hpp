#pragma once
// The automatic marking for segmentation (the seed's "fixed number of dilations and erosions", Fig.
// 6a): sure foreground = the rough mask eroded n_e times, sure background = outside the mask
// dilated n_d times, unknown = the band between. Each step is one 3×3 erosion or dilation.
//
// With the empty scene, the band loses the pixels that still show it unchanged: the dilation that
// guards against a rough mask too small at the object's outline also swallows every hole and gap
// narrower than twice its width (a mug's handle, the space between a figure's legs), where colour
// alone then lets the object grow across; the empty scene says which of those pixels show the
// background as it was.

#include <opencv2/core.hpp>

#include "easel/perception/trimap_labels.hpp"

namespace easel::perception {

struct TrimapOptions {
  /// n_e and n_d; a negative value means "scaled to the image": round(fraction · min(width,
  /// height)), at least 1. At the robot's 280×200 the default fractions give 4 and 6 (ALGORITHMS.md
  /// §2.2: 3–6).
  int erosions = -1;
  int dilations = -1;
  double erosion_fraction = 0.02;
  double dilation_fraction = 0.03;
  /// With the empty scene: a band pixel outside the rough mask is sure background when it shows
  /// the empty scene unchanged: its CIE76 ΔE to the empty scene (both blurred by a 3×3 Gaussian
  /// against sensor noise) is below this, and either its disparity agrees with the empty scene's
  /// (EmptySceneEvidence::background_depth) or it shows the empty scene's own texture (below).
  /// Colour alone is not enough: an object part with the wall's colour (a cream dot on a vase)
  /// looks unchanged, yet stands nearer and lacks the wall's mottling. Sensor noise of a static
  /// scene is ~1–2 ΔE; a shadow or a reflection the object casts is more. 0 turns it off.
  double unchanged_delta_e = 4.0;
  /// The texture test: over an `unchanged_window`² window the scene's lightness correlates with
  /// the empty scene's above `unchanged_min_correlation` (zero-mean normalised cross-correlation),
  /// and the empty scene's lightness varies there by at least `unchanged_min_texture` (standard
  /// deviation, L* units; the renderer's sensor noise alone gives ~0.6). The stereo matcher's
  /// fattening puts the object's depth on a hole through it (a mug's handle), where only the
  /// texture says "wall".
  int unchanged_window = 7;
  /// The rule leaves the band this many pixels wide around the rough mask whatever it finds
  /// (3×3 dilations; negative = a third of the erosion count, at least 1: 3 px at 640×480): an
  /// object's rim of wall colour (a vase's cream lip) loses to background seeds right beside it.
  /// Chosen among 0, 3, 5 and 10 px on the rendered scenes (docs/scenes.md): 10 keeps gaps between
  /// a figure's legs closed, 0 costs the vase its rim.
  int unchanged_margin = -1;
  double unchanged_min_correlation = 0.8;
  double unchanged_min_texture = 1.0;
  /// The unchanged pixels are eroded this many times (3×3) first, so that an isolated object pixel
  /// that matches the background by chance does not become sure background.
  int unchanged_erosions = 1;
  /// The mirror rule, with the empty scene: a band pixel inside the rough mask, at least the
  /// margin above from its outline, is sure foreground when the scene there clearly differs from
  /// the empty scene (ΔE, blurred as above, of at least this) and its disparity is valid and in
  /// front of the empty scene's (EmptySceneEvidence::foreground_depth). An object part of the
  /// background's colour (a book's page edges against a beige wall) is then held by what the 3D
  /// evidence says instead of being given to the background by colour similarity. A shadow the
  /// object casts changes the colour but not the depth, so it stays unknown, also where the matcher
  /// found no disparity. The changed pixels are eroded `unchanged_erosions` times too, and the rule
  /// needs all of the evidence (scene, empty scene, background_depth, foreground_depth). 0 turns it
  /// off.
  double changed_delta_e = 6.0;
};

/// Throws std::invalid_argument naming the first bad field.
void validate(const TrimapOptions& options);

struct Trimap {
  cv::Mat labels;  ///< CV_8U: kTrimapBackground / kTrimapUnknown / kTrimapForeground
  int erosions = 0;
  int dilations = 0;
  int unchanged_pixels = 0;  ///< band pixels made sure background by the empty scene
  int changed_pixels = 0;    ///< band pixels made sure foreground by the empty scene
  [[nodiscard]] double share(unsigned char label) const;  ///< fraction of pixels with `label`
};

/// `rough_mask`: CV_8UC1, non-zero = foreground. Throws std::invalid_argument when the mask is
/// empty (no foreground at all) or when the erosions leave no sure foreground (say how many and the
/// mask size).
[[nodiscard]] Trimap make_trimap(const cv::Mat& rough_mask, const TrimapOptions& options = {});

/// What the background subtraction saw, for the unchanged-background rule (all the rough mask's
/// size, as BackgroundSubtractionResult and the rectified views give them).
struct EmptySceneEvidence {
  cv::Mat scene_bgr;         ///< CV_8UC3, the scene
  cv::Mat background_bgr;    ///< CV_8UC3, the empty scene
  cv::Mat background_depth;  ///< CV_8UC1, non-zero where the disparity agrees with the empty scene
  /// CV_8UC1, non-zero where the disparity says "in front of the empty scene"
  /// (BackgroundSubtractionResult::foreground_depth). Empty: the mirror rule (changed_delta_e) is
  /// skipped.
  cv::Mat foreground_depth;
};

/// The same, with the empty scene's evidence; an empty `evidence` (no images) skips the rule.
/// Throws std::invalid_argument naming a bad input.
[[nodiscard]] Trimap make_trimap(const cv::Mat& rough_mask, const TrimapOptions& options,
                                 const EmptySceneEvidence& evidence);

/// The counts actually used for an image of `size`.
[[nodiscard]] int resolved_erosions(const TrimapOptions& options, const cv::Size& size);
[[nodiscard]] int resolved_dilations(const TrimapOptions& options, const cv::Size& size);

}  // namespace easel::perception
