#pragma once
// Digital visual feedback (the seed's "plan, act, and sense"): execute the plan on the canvas
// model, compare canvas and reduced target in Lab inside the mask, plan new strokes only where ΔE76
// exceeds a threshold, and repeat up to R rounds. Round 0 is the open-loop plan.

#include <vector>

#include "easel/perception/orientation.hpp"
#include "easel/planning/canvas.hpp"
#include "easel/planning/execution.hpp"
#include "easel/planning/logistics.hpp"
#include "easel/planning/ordering.hpp"
#include "easel/planning/stroke_planner.hpp"

namespace easel::planning {

struct FeedbackOptions {
  int max_rounds = 3;              ///< R, feedback rounds after the open-loop round 0
  double delta_e_threshold = 5.0;  ///< a pixel needs paint while its ΔE76 exceeds this
  StrokePlannerOptions planner;    ///< used for round 0 (and the feedback rounds but for the radii)
  /// Brush radii of the feedback rounds (strictly decreasing); empty = planner.radii_mm. What is
  /// left after a round is mostly too small for the big brushes, so finer ones help.
  std::vector<double> feedback_radii_mm;
  /// max_spill_fraction of the feedback rounds: what a repair stroke covers besides its target is
  /// already right, so by default it may cover none of it.
  double feedback_spill_fraction = 0.0;
  OrderingOptions ordering;
  PaintLogisticsOptions logistics;
  PaintModelOptions paint;
};

/// Throws std::invalid_argument naming the field.
void validate(const FeedbackOptions& options);

struct FeedbackRound {
  int round = 0;
  int strokes = 0;
  int dips = 0;
  int washes = 0;
  double travel_mm = 0;
  double paint_length_mm = 0;
  CanvasScore score;  ///< after this round's strokes
};

struct FeedbackResult {
  Canvas canvas;
  std::vector<PaintSchedule> schedules;  ///< one per round executed
  std::vector<FeedbackRound> rounds;
};

/// `initial` (optional) replaces round 0's plan, e.g. a plan read back from strokes.json.
[[nodiscard]] FeedbackResult paint_with_feedback(const cv::Mat& labels, const cv::Mat& mask,
                                                 const Palette& palette,
                                                 const perception::OrientationField& orientation,
                                                 const CanvasMapping& mapping,
                                                 const FeedbackOptions& options = {},
                                                 const PaintSchedule* initial = nullptr);

}  // namespace easel::planning
