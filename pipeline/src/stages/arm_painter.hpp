#pragma once
// The paint stage's painter when the job has an arm: each round's schedule becomes a tool path
// (planning::build_trajectory with the plan's tool settings), the arm paints it stroke by stroke,
// and the arm's view of the canvas is resampled into the target's pixel grid for the feedback
// loop. An arm without a camera is followed by the 2D paint model instead. While a round runs, the
// job's pause and cancel reach the arm between strokes, or at once (options.hold,
// arm_job_control.hpp) and the arm's state
// goes to the observer at most ten times a second (arm_state_sampler.hpp). Private to the
// pipeline's stages.

#include <chrono>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "easel/pipeline/arm.hpp"
#include "easel/pipeline/stage.hpp"
#include "easel/planning/feedback.hpp"
#include "easel/planning/trajectory_builder.hpp"
#include "stages/arm_job_control.hpp"
#include "stages/paint_pace.hpp"
#include "stages/planning_inputs.hpp"

namespace easel::pipeline::stages::detail {

struct ArmPainterOptions {
  planning::ToolPathOptions tool;
  planning::PaintModelOptions paint;  ///< paper colour; the twin of an arm that cannot sense
  int snapshot_every_strokes = 25;
  int total_rounds = 1;  ///< for progress fractions
  /// The feedback loop's stroke limits (max_round_share, max_strokes; planning::round_stroke_cap):
  /// how many strokes the rounds still to come may paint, for the progress of the whole painting.
  planning::FeedbackOptions feedback;
  /// A sensed pixel counts as painted when its ΔE76 to the paper exceeds this (camera noise and
  /// 8-bit rounding stay below it).
  double paper_tolerance_delta_e = 2.0;
  /// At most one ArmStateEvent per interval (latest wins).
  std::chrono::milliseconds arm_state_interval{100};
  /// How long a job whose canvas comes from posted photos waits for each one; then the feedback
  /// loop ends with the rounds painted so far.
  std::chrono::milliseconds canvas_wait{std::chrono::minutes(10)};
  /// While it waits, pause and cancel are looked at this often.
  std::chrono::milliseconds canvas_poll{100};
  /// When a pause or a cancel reaches the arm during a round (arm_job_control.hpp).
  HoldPolicy hold = HoldPolicy::between_strokes;
};

class ArmPainter final : public planning::Painter {
 public:
  ArmPainter(Arm& arm, StageContext& ctx, const PaintTarget& target,
             const planning::CanvasMapping& mapping, ArmPainterOptions options);

  /// Throws std::runtime_error naming the arm and its error code when the arm refuses or fails,
  /// and JobCancelled when the job was cancelled (before the round, or between two of its strokes,
  /// or mid-stroke with HoldPolicy::at_once: the arm is stopped there and the strokes done so far
  /// stay on the canvas). Holds still while the job is paused (before the round, or between two
  /// strokes, or mid-stroke with at_once).
  planning::SensedCanvas paint(const planning::PaintSchedule& schedule, int round) override;

  /// False once a round's canvas could not be sensed (no photo in time, a photo without markers):
  /// there is nothing to plan a feedback round from.
  [[nodiscard]] bool wants_another_round() const override { return !feedback_ended_; }

  /// The canvas now, BGR in the target's pixel grid (what the arm senses live, or the twin).
  [[nodiscard]] cv::Mat canvas_now() { return live_bgr(); }
  /// The canvas after each round, BGR in the target's pixel grid.
  [[nodiscard]] const std::vector<cv::Mat>& round_images() const { return images_; }
  /// driver, strokes planned/executed (total and per round), sim (controller) and wall time.
  [[nodiscard]] nlohmann::json execution_json() const;

 private:
  /// How one round's execute() went.
  struct RoundRun {
    robot::ExecutionResult result;
    int planned = 0;                  ///< strokes in the round's trajectory
    double wall_s = 0.0;              ///< execute()'s wall-clock time
    double controller_s = 0.0;        ///< the arm's own clock over it
    bool stopped_for_cancel = false;  ///< ArmJobControl stopped the arm for the job's cancel
  };
  /// The round's trajectory on the arm, with the job's pause and cancel handed to it, its progress
  /// reported and its state sampled.
  [[nodiscard]] RoundRun execute_round(const planning::PaintSchedule& schedule,
                                       const planning::Trajectory& trajectory, int round);
  /// The round recorded for execution.json; throws JobCancelled, ArmAlarm or std::runtime_error
  /// when it did not finish.
  void end_round(const RoundRun& run, int round);
  /// The canvas after the round, sensed (and the simulator's truth beside it when there is one).
  [[nodiscard]] planning::SensedCanvas sense_round(int round);
  /// The rendered view, or the twin for every other canvas source (a camera's view of a canvas
  /// the arm stands in front of, or a photo someone must post, is no live view).
  [[nodiscard]] cv::Mat live_bgr();
  /// The canvas after a round, from the arm's canvas source; the twin when it has none or could
  /// not sense it (then feedback_ended_).
  [[nodiscard]] cv::Mat round_bgr(int round);
  /// Waits for a posted photo of the canvas for feedback round `round`.
  [[nodiscard]] std::optional<CanvasView> await_posted_canvas(int round);
  /// `view` resampled into the target's pixel grid.
  [[nodiscard]] cv::Mat to_target_grid(const CanvasView& view) const;
  [[nodiscard]] bool twin_paints() const;
  /// Strokes of the whole painting as far as they can be known in `round` (planning `planned`):
  /// those of the rounds so far, and for each round still to come as many as one may paint.
  [[nodiscard]] int expected_strokes(int round, int planned) const;
  /// The stage's progress as a share of its time: elapsed / (elapsed + what is left), what is left
  /// timed by pace_ (strokes and trips to the pots of this round and the rounds to come), plus
  /// what the stage does after its last stroke. The server's ETA extrapolates this share.
  [[nodiscard]] double time_fraction(int round, int planned, int done_in_round, int trips_in_round,
                                     int trips_left_in_round) const;
  /// Where a sensed canvas (Lab) has paint: farther than the paper tolerance from the paper.
  [[nodiscard]] cv::Mat painted_pixels(const cv::Mat& lab) const;

  Arm& arm_;
  StageContext& ctx_;
  const PaintTarget& target_;
  planning::CanvasMapping mapping_;
  ArmPainterOptions options_;
  planning::Canvas twin_;
  std::vector<cv::Mat> images_;
  nlohmann::json rounds_ = nlohmann::json::array();
  int strokes_done_before_ = 0;     // in earlier rounds
  int strokes_planned_before_ = 0;  // in earlier rounds
  int round0_strokes_ = 0;
  int trips_done_before_ = 0;  // dips and washes in earlier rounds
  PaintPace pace_;
  bool feedback_ended_ = false;
  std::string feedback_end_reason_;
  int canvas_photos_ = 0;  // posted photos taken
};

}  // namespace easel::pipeline::stages::detail
