#pragma once
// A person's corrections to the cut: a box around the object, scribbles (foreground / background /
// unmarked), a trimap, or a mask. All in the view's pixels (the rectified left image). They turn
// into the trimap CIFS runs on, combined with the automatic trimap when there is one:
//   1. the base: the user's trimap if given; else the automatic trimap (of the user's mask, or of
//      the background stage's rough mask); else all unknown;
//   2. a box: everything outside it is sure background;
//   3. scribbles override whatever is under them;
//   4. when no sure foreground lies inside the box, the box's pixels not scribbled are made
//      unknown and seeds are found there from colour (box_seeds below);
//   5. with no sure background anywhere, the image's outer frame (1 px) is taken as background;
//   6. scribbles alone (no box, trimap or rough mask): refined by a graph cut over the whole
//      image (ScribbleCutOptions below).
// A trimap without any sure foreground after this is refused, naming what was given.

#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "easel/perception/segmentation.hpp"
#include "easel/perception/trimap_labels.hpp"

namespace easel::perception {

/// How a drawn or exported grey picture (scribbles, a trimap) is read: at most `background_max`
/// is background, at least `foreground_min` foreground, anything between unknown / unmarked. The
/// defaults split the range in thirds, so 0/128/255 trimaps read exactly and an alphamat-style
/// trimap (a grey unknown with noise or resampling halos) reads as meant.
struct MarkingThresholds {
  int background_max = 63;
  int foreground_min = 192;
};

/// Throws std::invalid_argument naming the field: 0 <= background_max < foreground_min <= 255.
void validate(const MarkingThresholds& thresholds);

/// `picture`: 8-bit, 1, 3 or 4 channels (colour is read as its grey, an alpha channel of 0 means
/// unmarked). Returns CV_8UC1 of kTrimapBackground / kTrimapUnknown / kTrimapForeground. Throws
/// std::invalid_argument naming `name` for an empty or non-8-bit picture.
[[nodiscard]] cv::Mat read_marking(const cv::Mat& picture, const std::string& name,
                                   const MarkingThresholds& thresholds = {});

struct Guidance {
  std::optional<cv::Rect> box;  ///< the object lies inside; must overlap the image
  cv::Mat scribbles;            ///< CV_8UC1 trimap values (read_marking); empty = none
  cv::Mat trimap;               ///< CV_8UC1 trimap values (read_marking); empty = none
  [[nodiscard]] bool empty() const { return !box && scribbles.empty() && trimap.empty(); }
};

/// Foreground seeds inside a box from colour alone, for when nothing else marks the object: the
/// box's pixels against the pixels outside it, in smoothed CIELAB histograms (a pixel's log
/// likelihood ratio, foreground = the box's colours, background = the outside's), iterated with
/// CIFS itself: each round's cut gives the next round's colour models and seeds, as GrabCut
/// re-estimates its GMMs; and a graph cut of GrabCut's energy on a coarse grid of the box, taken
/// instead when its energy is clearly lower (docs/perception-guidance.md).
struct BoxSeedOptions {
  int histogram_bins = 32;  ///< per Lab axis
  /// First round: seeds are the pixels whose colour is at least this much more likely (LLR) in
  /// the box than outside it (the box's model still holds its background: a lower bar than
  /// later rounds'; 0.3-1.0 measured, docs/perception-guidance.md) ...
  double first_seed_llr = 0.5;
  /// ... at least this share of the box's smaller side from its border (the box's rim is mostly
  /// background: the object touches it only at a few points) ...
  double inner_fraction = 0.2;
  /// ... eroded by this radius (px), so that a seed is a region and not a stray pixel of a
  /// colour the object shares with its surroundings.
  int first_seed_erosion = 2;
  /// Later rounds: the bar (LLR, foreground = the last cut) for seeds inside the cut and, negated,
  /// for background seeds in the box outside it.
  double seed_llr = 1.0;
  /// Later rounds' seed sets are opened by this radius (px).
  int seed_opening = 2;
  /// After a round, the cut eroded by this (px) seeds the next round's foreground, and the
  /// outside of the cut dilated by it its background, where the colour agrees.
  int cut_margin = 3;
  int rounds = 2;  ///< CIFS rounds (1 = seeds from colour only)
  /// The LLR map is smoothed by a Gaussian of this sigma (px) before it is thresholded: a seed
  /// is a region whose colours favour the box, not a pixel that happens to (0 = off).
  double llr_blur = 3.0;
  /// GrabCut's energy on a coarse grid of the box (0 = off, the rounds alone): this many
  /// iterations of two Gaussian mixtures (foreground = the box, then each cut; background = the
  /// rest, fitted on pixel samples) and a contrast-sensitive graph cut between the grid's cells.
  /// Its trimap is the cut with a band of `cut_band` px either side of its line left unknown.
  /// It fixes the rounds' whole-region failures (a region lost to a bad seed, docs/
  /// perception-guidance.md); the rounds are better on easy images, hence `choose_by_energy`.
  int cut_iterations = 3;
  int cut_cells = 5000;             ///< the grid has at most this many cells in the box
  double cut_smoothness = 50.0;     ///< GrabCut's γ, per pixel of boundary
  int gmm_components = 5;           ///< per side, full covariance (GrabCut's five)
  double gmm_variance_floor = 1.0;  ///< added to each covariance's diagonal (BGR units²)
  int gmm_fit_samples = 30000;      ///< the mixtures are fitted on about this many pixel samples
  int cut_band = 4;                 ///< px either side of the cut's line left unknown
  /// true: the rounds run too, and the cut's trimap is taken only when its GrabCut energy (with
  /// mixtures fitted to each labelling) is below the rounds' last cut's by `select_margin` of
  /// it; false: the cut's trimap is round 0 of the rounds.
  bool choose_by_energy = true;
  double select_margin = 0.04;
  int energy_refits = 0;  ///< refits of the mixtures after k-means when an energy is measured
};

/// Throws std::invalid_argument naming the first bad field.
void validate(const BoxSeedOptions& options);

/// Scribbles alone (no box, no trimap, no rough mask): CIFS on the scribbles, then GrabCut's
/// energy over the whole image on a coarse grid, its two colour mixtures fitted to CIFS's cut
/// (not to the scribbled pixels alone: a few strokes sample the object's colours too thinly),
/// the scribbled cells fixed, a contrast-sensitive Potts term between 8-neighbour cells, a lean
/// towards the side whose strokes are geodesically nearer, and only the foreground components
/// holding a foreground stroke kept; the line is then redrawn over single pixels near where it
/// lies. Its trimap (the line ± `cut_band` px unknown, the scribbles kept) is what CIFS then runs
/// on (docs/perception-guidance.md).
struct ScribbleCutOptions {
  /// GrabCut iterations of the grid's cut (0 = off: CIFS on the scribbles alone, as before
  /// 2026-12-24); the first fits the mixtures to CIFS's cut, each later one to the last cut.
  int cut_iterations = 2;
  int cut_cells = 20000;  ///< the grid has at most this many cells
  /// GrabCut's γ, per pixel of boundary (half the box's; with the lean 12 lost 0.001 and 50
  /// 0.007 of IoU on GrabCut-50's even half)
  double cut_smoothness = 25.0;
  int gmm_components = 5;           ///< per side, full covariance (GrabCut's five)
  double gmm_variance_floor = 1.0;  ///< added to each covariance's diagonal (BGR units²)
  int gmm_fit_samples = 30000;      ///< the mixtures are fitted on about this many pixel samples
  /// px either side of the refined line left unknown for CIFS (2-5 measured with the
  /// refinement; 6 was the default without it)
  int cut_band = 3;
  /// px either side of the grid's line within which a cut over single pixels redraws it (the
  /// grid's mixtures and lean, GrabCut's Potts weights between pixels; 0 = off, the grid's line
  /// as before 2026-12-25; 10-25 measured, docs/perception-guidance.md)
  int refine_band = 15;
  /// Per pixel, the weight of a lean towards the side whose strokes are geodesically nearer
  /// (colour-difference steps over the grid; 0 = off): a region the colours cannot place is
  /// the side of the strokes it is reached from without crossing an edge (3-8 measured within
  /// 0.004 on GrabCut-50's halves, docs/perception-guidance.md).
  double geodesic_weight = 5.0;
};

/// Throws std::invalid_argument naming the first bad field ("scribbles.<field>").
void validate(const ScribbleCutOptions& options);

struct GuidanceOptions {
  MarkingThresholds marking;
  BoxSeedOptions box;
  ScribbleCutOptions scribbles;
  SegmentationOptions segmentation;  ///< used by box_seeds' rounds
};

/// Throws std::invalid_argument naming the first bad field.
void validate(const GuidanceOptions& options);

/// The trimap inside `box` (clipped to the image) from colour: sure background outside, seeds
/// inside, unknown elsewhere. `image_bgr`: CV_8UC3. Throws std::invalid_argument when the box does
/// not overlap the image, leaves no pixel outside it, or no seed is found.
[[nodiscard]] cv::Mat box_seeds(const cv::Mat& image_bgr, const cv::Rect& box,
                                const GuidanceOptions& options = {});

/// The trimap CIFS runs on (the rules at the top of this file). `automatic`: the trimap of the
/// rough mask (CV_8UC1 trimap values), or empty when there is none. Throws std::invalid_argument
/// naming the guidance at fault ("box", "scribbles", "trimap") or "guidance" when nothing marks
/// any foreground.
[[nodiscard]] cv::Mat guided_trimap(const cv::Mat& image_bgr, const cv::Mat& automatic,
                                    const Guidance& guidance, const GuidanceOptions& options = {});

}  // namespace easel::perception
