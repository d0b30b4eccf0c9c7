#pragma once
// The seed's stroke planner (Section IV-B, eq. 5) with several brush radii, large to small.
//
// Per colour segment, a stroke starts where the number of not-yet-drawn same-colour pixels under
// the brush exceeds th_region = k_region·r², and marches along the orientation field (the direction
// along the boundary) while the next footprint still holds more than th_region of them — from the
// start in both directions. Only pixels of the stroke's colour become "drawn", so colours painted
// later may overlap. After the largest radius has done what it can, smaller radii pick up what is
// left; optional outline strokes first follow the object boundary with the smallest brush.

#include <opencv2/core.hpp>
#include <vector>

#include "easel/perception/orientation.hpp"
#include "easel/planning/canvas_mapping.hpp"
#include "easel/planning/ordering.hpp"
#include "easel/planning/palette.hpp"
#include "easel/planning/stroke.hpp"

namespace easel::planning {

struct StrokePlannerOptions {
  std::vector<double> radii_mm{4.0, 2.0, 1.0};  ///< brush footprint radii, strictly decreasing
  double k_region = 0.5;  ///< th_region = k_region·r², in (0, π) (π r² is the whole footprint)
  double step_factor = 1.0;  ///< step between stroke points = step_factor·r, in (0, 2]
  double start_spacing_factor =
      0.5;  ///< start candidates on a grid of start_spacing_factor·r, in (0, 2]
  double max_stroke_length_mm = 150;  ///< from the paint a load carries (see PaintLogisticsOptions)
  /// Largest share of a footprint that may fall outside the mask or on colours painted earlier
  /// (opaque paint would cover them); the smallest radius is exempt so that every pixel stays
  /// reachable.
  double max_spill_fraction = 0.25;
  /// In a repair plan (a `todo` is given) the smallest radius is not exempt from spill: a footprint
  /// may cover right pixels of other colours, or leave the mask, only up to this share of the
  /// wrong pixels of its own colour it repaints. A brush wider than a sliver of wrong pixels would
  /// otherwise spoil the sliver's neighbours, which the next round repaints, spoiling the first
  /// side again: with a ratio below 1 every repair leaves fewer wrong pixels than it found. In
  /// [0, 1).
  double repair_damage_per_gain = 0.5;
  /// A fill stroke must paint at least this much (mm²) of its colour's pixels first, or it is not
  /// planned and its pixels stay for other strokes: on an arm a dab costs a touch-down like a
  /// long stroke, and a dab on a speck smaller than the brush spoils more than it paints (on the
  /// sample, 500 of round 0's 787 strokes were such dabs; without them round 0 was as good).
  /// 0 = every stroke above th_region.
  double min_gain_mm2 = 3.0;
  /// The order colours are painted in; must match the OrderingOptions used afterwards.
  ColourOrder colour_order = ColourOrder::light_to_dark;
  bool outline = true;             ///< outline strokes along the object boundary
  double outline_radius_mm = 0.0;  ///< 0 = the smallest radius
};

/// Throws std::invalid_argument naming the field (k_region ≥ π or ≤ 0, radii empty / non-positive /
/// not decreasing, a brush larger than the canvas, ...).
void validate(const StrokePlannerOptions& options, const CanvasMapping& mapping);

/// Plans strokes for the target. `todo` (optional, CV_8UC1, nonzero = still to paint) restricts
/// planning to part of the mask — the feedback loop passes the pixels whose colour is still wrong;
/// empty = the whole mask. `error` (optional, CV_32FC1, the mask's size): each pixel's ΔE76 on the
/// canvas now; a stroke's Stroke::worth is then the error of the pixels it covers first, else its
/// gain_px. Strokes come out grouped by nothing in particular: order them with order_strokes().
/// Throws std::invalid_argument for a bad target (validate_target), bad options or a `todo` or
/// `error` whose size or type is wrong.
[[nodiscard]] std::vector<Stroke> plan_strokes(const cv::Mat& labels, const cv::Mat& mask,
                                               const Palette& palette,
                                               const perception::OrientationField& orientation,
                                               const CanvasMapping& mapping,
                                               const StrokePlannerOptions& options = {},
                                               const cv::Mat& todo = {}, const cv::Mat& error = {});

/// The `n` strokes of largest worth (Stroke::worth; ties keep the planned order), in the order
/// they were planned: a plan cut to a stroke budget. All of them when there are no more than `n`.
[[nodiscard]] std::vector<Stroke> keep_best_strokes(std::vector<Stroke> strokes, std::size_t n);

}  // namespace easel::planning
