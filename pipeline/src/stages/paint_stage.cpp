// "paint": executes strokes.json and runs the visual-feedback loop (compare with the reduced
// target in Lab inside the mask, replan where ΔE76 exceeds the threshold). Without an arm it paints
// on the 2D canvas model; with one (StageContext::arm) it paints on the arm and senses its canvas
// (arm_painter.hpp). Writes canvas.png (final), canvas_round_<k>.png, feedback.json and
// feedback_strokes.json (the strokes the feedback rounds added, in the strokes.json format); with
// an arm also execution.json (and recording.glb with the simulated one). A cancel while the arm
// paints stops it between strokes (or at once, mid-stroke, with `hold` "at_once") and leaves
// canvas.png and execution.json of what was painted.
// An arm whose canvas comes from posted photos waits after each round for one (canvas_wait_s) and
// keeps it as canvas_photo_round_<k>.jpg.

#include <nlohmann/json.hpp>

#include "easel/pipeline/arm.hpp"
#include "easel/pipeline/errors.hpp"
#include "easel/pipeline/params.hpp"
#include "easel/planning/feedback.hpp"
#include "easel/planning/strokes_io.hpp"
#include "session_recording.hpp"
#include "stages/arm_painter.hpp"
#include "stages/plan_settings.hpp"
#include "stages/planning_inputs.hpp"
#include "stages/stages.hpp"

namespace easel::pipeline::stages {
namespace {

nlohmann::json score_json(const planning::CanvasScore& s) {
  return {{"mean_delta_e76", s.mean_delta_e76},   {"covered_percent", s.covered_percent},
          {"correct_percent", s.correct_percent}, {"outside_percent", s.outside_percent},
          {"uncovered_px", s.uncovered_px},       {"wrong_px", s.wrong_px}};
}

class PaintStage final : public Stage {
 public:
  [[nodiscard]] std::string name() const override { return "paint"; }
  [[nodiscard]] bool reads_arm() const override { return true; }

  nlohmann::json configure(const nlohmann::json& section) override {
    ParamReader r(section, name());
    r.read<int>(
        "rounds", rounds_, [](const int& v) { return v >= 0 && v <= 20; }, "in [0, 20]");
    r.read<double>(
        "delta_e_threshold", delta_e_threshold_, [](const double& v) { return v > 0.0; },
        "positive");
    r.read<double>(
        "capacity_mm", paint_.capacity_mm, [](const double& v) { return v > 0.0; }, "positive");
    r.read<double>(
        "opaque_load", paint_.opaque_load, [](const double& v) { return v > 0.0 && v <= 1.0; },
        "in (0, 1]");
    r.read<std::vector<double>>("feedback_radii_mm", feedback_radii_mm_);
    r.read<double>(
        "feedback_spill_fraction", feedback_spill_fraction_,
        [](const double& v) { return v >= 0.0 && v <= 1.0; }, "in [0, 1]");
    r.read<double>(
        "repair_damage_per_gain", repair_damage_per_gain_,
        [](const double& v) { return v >= 0.0 && v < 1.0; }, "in [0, 1)");
    const auto non_negative = [](const double& v) { return v >= 0.0; };
    r.read<double>("max_round_share", feedback_.max_round_share, non_negative,
                   ">= 0 (0 = no limit)");
    r.read<double>("min_repair_gain_mm2", feedback_.min_repair_gain_mm2, non_negative, ">= 0");
    r.read<double>("min_colour_gain_mm2", feedback_.min_colour_gain_mm2, non_negative, ">= 0");
    r.read<bool>("worth_by_error", feedback_.worth_by_error);
    r.read<int>(
        "snapshot_every_strokes", snapshot_every_strokes_, [](const int& v) { return v >= 1; },
        ">= 1");
    r.read<double>(
        "canvas_wait_s", canvas_wait_s_, [](const double& v) { return v > 0.0 && v <= 86400.0; },
        "in (0, 86400]");
    r.read<bool>("preview", preview_);
    // When the job's pause and cancel reach an arm mid-round (arm_job_control.hpp); the one place
    // the text is checked.
    std::string hold = detail::to_string(hold_);
    r.read<std::string>(
        "hold", hold, [](const std::string& h) { return h == "between_strokes" || h == "at_once"; },
        "\"between_strokes\" or \"at_once\"");
    hold_ = detail::hold_policy_from_string(hold);
    r.finish();
    for (std::size_t i = 0; i < feedback_radii_mm_.size(); ++i) {
      if (!(feedback_radii_mm_[i] > 0.0) ||
          (i > 0 && !(feedback_radii_mm_[i] < feedback_radii_mm_[i - 1]))) {
        throw ParamError(name() + ".feedback_radii_mm", "must be positive and strictly decreasing");
      }
    }
    return r.resolved();
  }

  [[nodiscard]] bool applicable(const JobDirectory& dir, std::string& reason) const override {
    if (preview_) {
      // The dashboard's editor: the cut and the plan for a person to look at, then a rerun with
      // preview false paints them (every stage before this one reused).
      reason =
          "a preview: the strokes are planned (strokes.json, strokes.svg); rerun with "
          "paint.preview false to paint them";
      return false;
    }
    return detail::has_all(dir, {"mask.png", "labels.png", "palette.json", "strokes.json"}, reason);
  }

  void run(StageContext& ctx) override {
    const auto target = detail::read_paint_target(ctx.dir());
    const nlohmann::json strokes_json = ctx.dir().read_json("strokes.json");
    const auto plan = planning::strokes_from_json(strokes_json);
    if (plan.mapping.image_size != target.mask.size()) {
      throw std::invalid_argument("strokes.json was planned for another image size than mask.png");
    }
    if (plan.palette.size() != target.palette.size()) {
      throw std::invalid_argument(
          "strokes.json and palette.json have different numbers of colours");
    }
    if (!strokes_json.contains("summary") || !strokes_json["summary"].contains("planner")) {
      throw std::invalid_argument(
          "strokes.json: summary.planner is missing (not written by 'plan')");
    }
    const auto settings = detail::PlanSettings::from_json(strokes_json["summary"]["planner"]);

    planning::FeedbackOptions fo = feedback_;
    fo.max_strokes = settings.stroke_budget;
    fo.max_rounds = rounds_;
    fo.delta_e_threshold = delta_e_threshold_;
    fo.planner = settings.planner;
    fo.ordering = settings.ordering();
    fo.logistics = settings.logistics;
    fo.paint = paint_;
    fo.feedback_spill_fraction = feedback_spill_fraction_;
    fo.repair_damage_per_gain = repair_damage_per_gain_;
    fo.feedback_radii_mm = feedback_radii_mm_.empty()
                               ? default_feedback_radii(settings, plan.mapping)
                               : feedback_radii_mm_;
    const perception::WindowedOrientationField field(target.mask,
                                                     settings.orientation(plan.mapping));
    if (ctx.arm() != nullptr) {
      paint_on_arm(ctx, *ctx.arm(), target, plan, settings, field, fo);
      return;
    }
    const auto result = planning::paint_with_feedback(target.labels, target.mask, target.palette,
                                                      field, plan.mapping, fo, &plan.schedule);

    // Only the last canvas exists after the loop; per-round pictures are replayed from the
    // schedules.
    planning::Canvas replay(target.mask.size(), plan.mapping.mm_per_px, paint_);
    nlohmann::json rounds = nlohmann::json::array();
    planning::PaintSchedule added;
    for (std::size_t k = 0; k < result.rounds.size(); ++k) {
      planning::execute(result.schedules[k], target.palette, replay);
      const cv::Mat bgr = replay.to_bgr();
      ctx.write_image("canvas_round_" + std::to_string(k) + ".png", bgr);
      ctx.snapshot(bgr);
      ctx.progress(static_cast<double>(k + 1) / static_cast<double>(result.rounds.size()),
                   "round " + std::to_string(k));
      rounds.push_back(round_json(result.rounds[k]));
      if (k > 0) {
        append(added, result.schedules[k]);
      }
    }
    ctx.write_image("canvas.png", result.canvas.to_bgr());
    write_feedback(ctx, fo, rounds, added, target.palette, plan.mapping);
    const int planned = planned_strokes(result.rounds);
    ctx.metrics()["strokes_planned"] = planned;
    ctx.metrics()["strokes_executed"] = planned;  // the model paints every stroke
  }

 private:
  void paint_on_arm(StageContext& ctx, Arm& arm, const detail::PaintTarget& target,
                    const planning::ParsedStrokes& plan, const detail::PlanSettings& settings,
                    const perception::OrientationField& field, planning::FeedbackOptions fo) {
    const robot::Capabilities caps = arm.driver().capabilities();
    // No feedback stroke finer than the brush can paint.
    fo.min_feedback_radius_mm = caps.min_footprint_radius_mm;
    if (!arm.can_sense() && fo.max_rounds > 0) {
      ctx.log(LogLevel::warning, "arm '" + arm.spec() +
                                     "' cannot sense the canvas: painting the open-loop plan "
                                     "only (no feedback rounds)");
      fo.max_rounds = 0;
    }
    arm.begin_job(target.palette);
    auto* recording = dynamic_cast<SessionRecording*>(&arm);
    if (recording != nullptr) {
      recording->start_recording();
    }
    detail::ArmPainterOptions po;
    po.tool = settings.tool;
    po.paint = paint_;
    po.snapshot_every_strokes = snapshot_every_strokes_;
    po.total_rounds = fo.max_rounds + 1;
    po.feedback = fo;
    po.canvas_wait = std::chrono::milliseconds(static_cast<long long>(canvas_wait_s_ * 1000.0));
    po.hold = hold_;
    detail::ArmPainter painter(arm, ctx, target, plan.mapping, po);
    planning::PainterFeedbackResult result;
    try {
      result = planning::paint_with_feedback(target.labels, target.mask, target.palette, field,
                                             plan.mapping, painter, fo, &plan.schedule);
    } catch (const JobCancelled&) {
      // The arm stopped (between strokes, or mid-stroke with hold at_once): what it painted is the
      // job's canvas for now (the stage counts as not run, so a resumed job paints again from a
      // fresh canvas).
      const cv::Mat canvas = painter.canvas_now();
      ctx.write_image("canvas.png", canvas);
      ctx.snapshot(canvas);
      nlohmann::json execution = painter.execution_json();
      execution["cancelled"] = true;
      ctx.write_json("execution.json", execution);
      if (recording != nullptr) {
        const std::vector<std::uint8_t> glb = recording->finish_recording();
        ctx.write_text("recording.glb", std::string(glb.begin(), glb.end()));
      }
      throw;
    }
    nlohmann::json rounds = nlohmann::json::array();
    planning::PaintSchedule added;
    for (std::size_t k = 0; k < result.rounds.size(); ++k) {
      ctx.write_image("canvas_round_" + std::to_string(k) + ".png", painter.round_images()[k]);
      rounds.push_back(round_json(result.rounds[k]));
      if (k > 0) {
        append(added, result.schedules[k]);
      }
    }
    ctx.write_image("canvas.png", painter.round_images().back());
    write_feedback(ctx, fo, rounds, added, target.palette, plan.mapping);
    const nlohmann::json execution = painter.execution_json();
    ctx.write_json("execution.json", execution);
    if (recording != nullptr) {
      const std::vector<std::uint8_t> glb = recording->finish_recording();
      ctx.write_text("recording.glb", std::string(glb.begin(), glb.end()));
      ctx.metrics()["recording_bytes"] = glb.size();
    }
    ctx.metrics()["arm"] = arm.spec();
    ctx.metrics()["strokes_planned"] = execution["strokes_planned"];
    ctx.metrics()["strokes_executed"] = execution["strokes_executed"];
    ctx.metrics()["real_time_factor"] = execution["real_time_factor"];
    if (execution["strokes_executed"] != execution["strokes_planned"]) {
      ctx.log(LogLevel::warning, "arm '" + arm.spec() + "' painted " +
                                     execution["strokes_executed"].dump() + " of " +
                                     execution["strokes_planned"].dump() +
                                     " strokes (the others did not keep the brush on the canvas)");
    }
  }

  void write_feedback(StageContext& ctx, const planning::FeedbackOptions& fo,
                      const nlohmann::json& rounds, const planning::PaintSchedule& added,
                      const planning::Palette& palette, const planning::CanvasMapping& mapping) {
    ctx.write_json("feedback.json", {{"delta_e_threshold", delta_e_threshold_},
                                     {"feedback_radii_mm", planning::feedback_radii(fo)},
                                     {"min_feedback_radius_mm", fo.min_feedback_radius_mm},
                                     {"rounds", rounds}});
    ctx.write_json(
        "feedback_strokes.json",
        planning::strokes_to_json(
            added, palette, mapping,
            {{"strokes", added.strokes.size()}, {"dips", added.dips}, {"washes", added.washes}}));
    ctx.metrics()["rounds"] = rounds;
  }

  static nlohmann::json round_json(const planning::FeedbackRound& r) {
    nlohmann::json j = {{"round", r.round},
                        {"strokes", r.strokes},
                        {"dips", r.dips},
                        {"washes", r.washes},
                        {"travel_mm", r.travel_mm},
                        {"paint_length_mm", r.paint_length_mm},
                        {"score", score_json(r.score)}};
    if (r.truth_score) {
      j["truth_score"] = score_json(*r.truth_score);
    }
    return j;
  }

  static int planned_strokes(const std::vector<planning::FeedbackRound>& rounds) {
    int n = 0;
    for (const auto& r : rounds) {
      n += r.strokes;
    }
    return n;
  }

  // Appends a feedback round's schedule to the strokes the feedback rounds added.
  static void append(planning::PaintSchedule& added, const planning::PaintSchedule& round) {
    const int offset = static_cast<int>(added.strokes.size());
    for (auto e : round.events) {
      e.before_stroke += offset;
      added.events.push_back(e);
    }
    added.strokes.insert(added.strokes.end(), round.strokes.begin(), round.strokes.end());
    added.dips += round.dips;
    added.washes += round.washes;
  }

  // The plan's brushes, then ever finer ones (halving) down to half a pixel: what is left after the
  // open-loop plan is mostly too small for the big brushes.
  static std::vector<double> default_feedback_radii(const detail::PlanSettings& s,
                                                    const planning::CanvasMapping& m) {
    std::vector<double> r = s.planner.radii_mm;
    while (m.to_px(r.back() / 2.0) >= 0.5) {
      r.push_back(r.back() / 2.0);
    }
    return r;
  }

  int rounds_ = 3;
  planning::FeedbackOptions feedback_;  // the stroke economy of the rounds
  double delta_e_threshold_ = 5.0;
  planning::PaintModelOptions paint_;
  std::vector<double> feedback_radii_mm_;
  double feedback_spill_fraction_ = 0.0;
  double repair_damage_per_gain_ = planning::FeedbackOptions{}.repair_damage_per_gain;
  int snapshot_every_strokes_ = 25;
  double canvas_wait_s_ = 600.0;  // for each posted canvas photo
  bool preview_ = false;          // plan only: the stage is skipped, saying so
  // between_strokes: a pause or cancel waits for the end of the stroke under way (no brush held
  // on the canvas); at_once: within about 10 ms, mid-stroke (arm_job_control.hpp).
  detail::HoldPolicy hold_ = detail::HoldPolicy::between_strokes;
};

}  // namespace

std::unique_ptr<Stage> make_paint_stage() {
  return std::make_unique<PaintStage>();
}

}  // namespace easel::pipeline::stages
