#include "easel/planning/feedback.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

namespace easel::planning {

void validate(const FeedbackOptions& o) {
  if (o.max_rounds < 0) {
    throw std::invalid_argument("feedback: max_rounds must be >= 0");
  }
  if (!(o.delta_e_threshold > 0.0)) {
    throw std::invalid_argument("feedback: delta_e_threshold must be positive");
  }
  if (!(o.repair_damage_per_gain >= 0.0 && o.repair_damage_per_gain < 1.0)) {
    throw std::invalid_argument("feedback: repair_damage_per_gain must be in [0, 1)");
  }
  if (!(o.min_feedback_radius_mm >= 0.0)) {
    throw std::invalid_argument("feedback: min_feedback_radius_mm must be >= 0");
  }
  if (o.max_strokes < 0) {
    throw std::invalid_argument("feedback: max_strokes must be >= 0");
  }
  if (!(o.max_round_share >= 0.0)) {
    throw std::invalid_argument("feedback: max_round_share must be >= 0");
  }
  if (!(o.min_repair_gain_mm2 >= 0.0) || !(o.min_colour_gain_mm2 >= 0.0)) {
    throw std::invalid_argument(
        "feedback: min_repair_gain_mm2 and min_colour_gain_mm2 must be >= 0");
  }
  validate(o.paint);
  if (!(o.logistics.dip_interval_mm > 0.0)) {
    throw std::invalid_argument("feedback: logistics.dip_interval_mm must be positive");
  }
}

SensedCanvas ModelPainter::paint(const PaintSchedule& schedule, int /*round*/) {
  execute(schedule, palette_, canvas_);
  SensedCanvas sensed;
  sensed.lab = canvas_.lab();
  sensed.painted = canvas_.painted();
  return sensed;
}

int round0_strokes(const FeedbackOptions& o) {
  if (o.max_strokes <= 0) {
    return std::numeric_limits<int>::max();
  }
  return std::max(1, static_cast<int>(std::lround(o.max_strokes / (1.0 + o.max_round_share))));
}

namespace {

// What a feedback round may paint of its plan (each of its strokes is worth its touch-down:
// min_repair_gain_mm2): colours worth their wash and dip, and no more than the round's share
// of the budget — the most useful first.
std::vector<Stroke> worth_painting(std::vector<Stroke> strokes, const FeedbackOptions& o,
                                   const CanvasMapping& mapping, int round0, int painted) {
  if (o.min_colour_gain_mm2 > 0.0) {
    const double px_area = mapping.mm_per_px * mapping.mm_per_px;
    std::map<int, double> colour_gain;
    for (const auto& s : strokes) {
      colour_gain[s.colour] += s.gain_px * px_area;
    }
    std::erase_if(strokes,
                  [&](const Stroke& s) { return colour_gain[s.colour] < o.min_colour_gain_mm2; });
  }
  return keep_best_strokes(std::move(strokes),
                           static_cast<std::size_t>(round_stroke_cap(o, round0, painted)));
}

}  // namespace

int round_stroke_cap(const FeedbackOptions& o, int round0_strokes, int painted) {
  int cap = std::numeric_limits<int>::max();
  if (o.max_round_share > 0.0) {
    cap = static_cast<int>(
        std::max(1.0, std::floor(o.max_round_share * static_cast<double>(round0_strokes))));
  }
  if (o.max_strokes > 0) cap = std::min(cap, std::max(0, o.max_strokes - painted));
  return cap;
}

std::vector<double> feedback_radii(const FeedbackOptions& o) {
  std::vector<double> radii =
      o.feedback_radii_mm.empty() ? o.planner.radii_mm : o.feedback_radii_mm;
  if (!(o.min_feedback_radius_mm > 0.0)) {
    return radii;
  }
  std::erase_if(radii, [&](double r) { return r < o.min_feedback_radius_mm; });
  if (radii.empty()) {
    radii.push_back(o.min_feedback_radius_mm);
  }
  return radii;
}

PainterFeedbackResult paint_with_feedback(const cv::Mat& labels, const cv::Mat& mask,
                                          const Palette& palette,
                                          const perception::OrientationField& orientation,
                                          const CanvasMapping& mapping, Painter& painter,
                                          const FeedbackOptions& options,
                                          const PaintSchedule* initial) {
  validate(options);
  validate_target(labels, mask, palette);
  validate(options.planner, mapping);
  StrokePlannerOptions touch_up = options.planner;
  touch_up.radii_mm = feedback_radii(options);
  touch_up.max_spill_fraction = options.feedback_spill_fraction;
  touch_up.repair_damage_per_gain = options.repair_damage_per_gain;
  touch_up.min_gain_mm2 = options.min_repair_gain_mm2;
  try {
    validate(touch_up, mapping);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("feedback_radii_mm: ") + e.what());
  }
  const cv::Mat target = target_lab(labels, mask, palette, options.paint.paper);
  PainterFeedbackResult result;
  int painted = 0;  // strokes of the rounds so far

  for (int round = 0; round <= options.max_rounds; ++round) {
    PaintSchedule schedule;
    if (round == 0 && initial != nullptr) {
      schedule = *initial;
    } else {
      cv::Mat todo;
      if (round > 0 && !painter.wants_another_round()) {
        break;
      }
      if (round > 0) {
        // The canvas also shows where no paint is: a target colour within the threshold of the
        // paper would otherwise stay bare.
        todo = wrong_pixels(result.canvas.lab, target, mask, options.delta_e_threshold) |
               ((result.canvas.painted == 0) & (mask > 0));
        if (cv::countNonZero(todo) == 0) {
          break;
        }
      }
      cv::Mat error;
      if (options.worth_by_error) {
        error = round == 0 ? delta_e76_image(options.paint.paper, target, mask)
                           : delta_e76_image(result.canvas.lab, target, mask);
      }
      auto strokes = plan_strokes(labels, mask, palette, orientation, mapping,
                                  round == 0 ? options.planner : touch_up, todo, error);
      if (round == 0) {
        strokes = keep_best_strokes(std::move(strokes),
                                    static_cast<std::size_t>(round0_strokes(options)));
      } else {
        strokes = worth_painting(std::move(strokes), options, mapping,
                                 result.rounds.front().strokes, painted);
      }
      // What is still wrong is narrower than every brush can repaint without spoiling more, or
      // not worth a stroke, or the budget is spent.
      if (round > 0 && strokes.empty()) {
        break;
      }
      for (auto& s : strokes) {
        s.round = round;
      }
      schedule = schedule_paint(order_strokes(std::move(strokes), palette, options.ordering),
                                mapping, options.logistics);
    }
    result.canvas = painter.paint(schedule, round);
    if (result.canvas.lab.size() != mask.size() || result.canvas.painted.size() != mask.size()) {
      throw std::invalid_argument(
          "feedback: the painter sensed a canvas of another size than the mask");
    }
    FeedbackRound r;
    r.round = round;
    r.strokes = static_cast<int>(schedule.strokes.size());
    painted += r.strokes;
    r.dips = schedule.dips;
    r.washes = schedule.washes;
    r.travel_mm = schedule.travel_mm;
    r.paint_length_mm = schedule.paint_length_mm;
    r.score = score_canvas(result.canvas.lab, result.canvas.painted, target, mask,
                           options.delta_e_threshold);
    if (!result.canvas.truth_lab.empty()) {
      r.truth_score = score_canvas(result.canvas.truth_lab, result.canvas.truth_painted, target,
                                   mask, options.delta_e_threshold);
    }
    result.rounds.push_back(r);
    result.schedules.push_back(std::move(schedule));
  }
  return result;
}

FeedbackResult paint_with_feedback(const cv::Mat& labels, const cv::Mat& mask,
                                   const Palette& palette,
                                   const perception::OrientationField& orientation,
                                   const CanvasMapping& mapping, const FeedbackOptions& options,
                                   const PaintSchedule* initial) {
  // The inputs are checked before the canvas is made, so the errors name them and not the canvas.
  validate(options);
  validate_target(labels, mask, palette);
  validate(options.planner, mapping);
  ModelPainter painter(Canvas(mask.size(), mapping.mm_per_px, options.paint), palette);
  auto run =
      paint_with_feedback(labels, mask, palette, orientation, mapping, painter, options, initial);
  return {painter.release(), std::move(run.schedules), std::move(run.rounds)};
}

}  // namespace easel::planning
