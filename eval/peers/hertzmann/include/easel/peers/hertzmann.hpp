#pragma once
// Hertzmann, "Painterly rendering with curved brush strokes of multiple sizes" (SIGGRAPH 1998), as
// described in ALGORITHMS.md §7.1, painting on Easel's 2D canvas model so that it can be compared
// with the planner stroke for stroke.
//
// Adaptations, all needed to run it on a robot's canvas: the reference is the reduced target inside
// the mask (no strokes start outside it); a stroke's colour is the reference colour at its start
// snapped to the nearest palette paint (a robot has only those pots); each layer's strokes are
// painted through the same dip/wash logistics and paint-load model as the planner's.

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "easel/planning/canvas.hpp"
#include "easel/planning/canvas_mapping.hpp"
#include "easel/planning/logistics.hpp"
#include "easel/planning/palette.hpp"
#include "easel/planning/stroke.hpp"

namespace easel::peers {

/// The "impressionist" preset.
struct HertzmannOptions {
  std::vector<double> radii_px{8.0, 4.0, 2.0};  ///< R_1 > R_2 > ...
  double threshold = 100.0;       ///< T, on the Euclidean RGB difference (0..255 scale)
  double curvature_filter = 1.0;  ///< f_c
  double blur_factor = 0.5;       ///< f_σ
  double grid_factor = 1.0;       ///< f_g
  int min_length = 4;
  int max_length = 16;
  std::uint32_t seed = 1;  ///< the random painting order within a layer
};

/// Paints `reference_bgr` (8-bit) inside `mask` onto `canvas` layer by layer and returns every
/// stroke in the order it was painted. Throws std::invalid_argument for mismatched sizes or bad
/// options.
[[nodiscard]] std::vector<planning::Stroke> hertzmann_paint(
    const cv::Mat& reference_bgr, const cv::Mat& mask, const planning::Palette& palette,
    const planning::CanvasMapping& mapping, const planning::PaintLogisticsOptions& logistics,
    const HertzmannOptions& options, planning::Canvas& canvas);

/// Logistics for strokes whose order must be kept (Hertzmann's layers overpaint each other): a wash
/// and a dip whenever the colour changes, a dip every L mm otherwise.
[[nodiscard]] planning::PaintSchedule schedule_in_order(
    std::vector<planning::Stroke> strokes, const planning::CanvasMapping& mapping,
    const planning::PaintLogisticsOptions& logistics);

}  // namespace easel::peers
