#pragma once
// Visual feedback (the seed's "plan, act, and sense"): execute the plan, sense the canvas, compare
// it with the reduced target in Lab inside the mask, plan new strokes only where ΔE76 exceeds a
// threshold, and repeat up to R rounds. Round 0 is the open-loop plan.
//
// Who executes and senses is a Painter: the 2D paint model (digital feedback, ModelPainter) or an
// arm with a camera (or the simulated studio's canvas texture).

#include <optional>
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
  /// The smallest feedback radius's net-gain rule (StrokePlannerOptions::repair_damage_per_gain):
  /// it may spoil right pixels only up to this share of the wrong ones it repaints. In [0, 1).
  double repair_damage_per_gain = 0.5;
  /// The painter's smallest footprint (mm; 0 = no limit). Feedback radii below it are dropped (a
  /// brush cannot paint them); when none is left, this radius alone is used.
  double min_feedback_radius_mm = 0.0;
  /// Strokes of all rounds together, round 0 included (0 = no limit). A round 0 plan larger than
  /// the budget is cut to its most useful strokes (largest gain) with round0_strokes(); the
  /// feedback rounds share what is left, most useful first.
  int max_strokes = 0;
  /// Rank strokes (for the budget and the round caps) by the error they remove — each pixel they
  /// paint first counts with its ΔE76 on the canvas before the round (the paper's in round 0) —
  /// instead of by the pixels they paint: the mean ΔE76 is what the budget buys, and a bare
  /// pixel (ΔE to the paper) is worth more than one a near colour already covers.
  bool worth_by_error = true;
  /// A feedback round paints at most this share of round 0's strokes (0 = no limit), its most
  /// useful ones: the rest waits for the next round, planned from what is sensed then.
  double max_round_share = 0.5;
  /// A repair stroke must repaint at least this much (mm²) of wrong pixels of its colour. One
  /// that repaints less is not worth a touch-down: on an arm it costs as much time as a long one,
  /// and what it would fix is mostly the edge between two colours, which a brush cannot place
  /// more finely. 0 = every stroke.
  double min_repair_gain_mm2 = 1.0;
  /// In a feedback round, a colour whose repair strokes together repaint less than this (mm²)
  /// is left out of the round: its wash and dip would cost more than it gains. 0 = none left out.
  double min_colour_gain_mm2 = 20.0;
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
  CanvasScore score;  ///< after this round's strokes, as sensed
  /// The same against the painter's ground truth, when it has one (a simulator's own canvas):
  /// what was painted, without what sensing adds (blur at colour edges, noise).
  std::optional<CanvasScore> truth_score;
};

/// A canvas as the loop sees it, in the target's pixel grid.
struct SensedCanvas {
  cv::Mat lab;      ///< CV_32FC3, true-scale Lab
  cv::Mat painted;  ///< CV_8UC1, 255 where there is paint
  /// The canvas as it really is, in the same grid and types, when the painter knows it (a
  /// simulator); empty otherwise. Only scored, never planned from.
  cv::Mat truth_lab;
  cv::Mat truth_painted;
};

/// Executes one round's schedule on top of what is already on the canvas and senses the result.
class Painter {
 public:
  virtual ~Painter() = default;
  /// `round` 0 is the open-loop plan. Throws to end the loop (the error names what failed).
  virtual SensedCanvas paint(const PaintSchedule& schedule, int round) = 0;
  /// Asked before each feedback round: false ends the loop with the rounds painted so far (a
  /// painter that could not sense the last round's canvas has nothing to plan from).
  [[nodiscard]] virtual bool wants_another_round() const { return true; }
};

/// The 2D paint model as a painter: what paint_with_feedback uses.
class ModelPainter final : public Painter {
 public:
  ModelPainter(Canvas canvas, const Palette& palette)
      : canvas_(std::move(canvas)), palette_(palette) {}
  SensedCanvas paint(const PaintSchedule& schedule, int round) override;
  [[nodiscard]] const Canvas& canvas() const { return canvas_; }
  [[nodiscard]] Canvas release() { return std::move(canvas_); }

 private:
  Canvas canvas_;
  const Palette& palette_;
};

/// How many strokes round 0 may paint under `max_strokes` (with `max_round_share` reserved for
/// one feedback round): max_strokes / (1 + max_round_share); no limit (INT_MAX) without a budget.
[[nodiscard]] int round0_strokes(const FeedbackOptions& options);

/// The most strokes a feedback round may paint: max_round_share of round 0's `round0_strokes` (at
/// least 1), within what max_strokes leaves after the `painted` ones; INT_MAX without limits.
[[nodiscard]] int round_stroke_cap(const FeedbackOptions& options, int round0_strokes, int painted);

/// The radii the feedback rounds use: feedback_radii_mm (or planner.radii_mm) without those
/// below min_feedback_radius_mm (or that radius alone when none is left).
[[nodiscard]] std::vector<double> feedback_radii(const FeedbackOptions& options);

struct PainterFeedbackResult {
  SensedCanvas canvas;                   ///< as sensed after the last round
  std::vector<PaintSchedule> schedules;  ///< one per round executed
  std::vector<FeedbackRound> rounds;
};

/// The loop with any painter. Same planning as paint_with_feedback; scores come from what the
/// painter senses.
[[nodiscard]] PainterFeedbackResult paint_with_feedback(
    const cv::Mat& labels, const cv::Mat& mask, const Palette& palette,
    const perception::OrientationField& orientation, const CanvasMapping& mapping, Painter& painter,
    const FeedbackOptions& options = {}, const PaintSchedule* initial = nullptr);

struct FeedbackResult {
  Canvas canvas;
  std::vector<PaintSchedule> schedules;  ///< one per round executed
  std::vector<FeedbackRound> rounds;
};

/// On the 2D paint model (ModelPainter). `initial` (optional) replaces round 0's plan, e.g. a plan
/// read back from strokes.json.
[[nodiscard]] FeedbackResult paint_with_feedback(const cv::Mat& labels, const cv::Mat& mask,
                                                 const Palette& palette,
                                                 const perception::OrientationField& orientation,
                                                 const CanvasMapping& mapping,
                                                 const FeedbackOptions& options = {},
                                                 const PaintSchedule* initial = nullptr);

}  // namespace easel::planning
