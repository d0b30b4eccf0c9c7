#include "stages/arm_painter.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "easel/perception/canvas_markers.hpp"
#include "easel/perception/colour_space.hpp"
#include "easel/pipeline/errors.hpp"
#include "easel/planning/execution.hpp"
#include "stages/arm_job_control.hpp"
#include "stages/arm_state_sampler.hpp"

namespace easel::pipeline::stages::detail {

ArmPainter::ArmPainter(Arm& arm, StageContext& ctx, const PaintTarget& target,
                       const planning::CanvasMapping& mapping, ArmPainterOptions options)
    : arm_(arm),
      ctx_(ctx),
      target_(target),
      mapping_(mapping),
      options_(std::move(options)),
      twin_(target.mask.size(), mapping.mm_per_px, options_.paint),
      pace_() {}

int ArmPainter::expected_strokes(int round, int planned) const {
  int total = strokes_planned_before_ + planned;
  for (int r = round + 1; r < options_.total_rounds; ++r) {
    const int cap = planning::round_stroke_cap(options_.feedback, round0_strokes_, total);
    // Without a share limit a repair round is guessed as large as round 0.
    total += cap == std::numeric_limits<int>::max() ? round0_strokes_ : cap;
  }
  return std::max(1, total);
}

double ArmPainter::time_fraction(int round, int planned, int done_in_round, int trips_in_round,
                                 int trips_left_in_round) const {
  const auto now = std::chrono::steady_clock::now();
  const int rounds_left = std::max(0, options_.total_rounds - 1 - round);
  const int to_come = expected_strokes(round, planned) - strokes_planned_before_ - planned;
  PaintPace::Left l;
  l.strokes_in_round = planned - done_in_round;
  l.strokes_planned_in_round = planned;
  l.trips_in_round = trips_left_in_round;
  l.rounds = to_come > 0 ? rounds_left : 0;
  l.strokes_per_round = rounds_left > 0 ? std::max(0, to_come) / rounds_left : 0;
  // Each round to come dips and washes as this repair round does; after round 0, once per colour
  // (a dip each, a wash between two).
  l.trips_per_round = round > 0 ? trips_in_round : 2 * static_cast<int>(target_.palette.size()) - 1;
  const double elapsed = pace_.elapsed(now);
  double left = pace_.seconds_left(l, now);
  // After the last stroke the stage still senses the canvas, as between two rounds, and writes
  // what it painted; before the first pause between rounds, about a tenth of the painting's time
  // (the sample with the simulated arm).
  constexpr double kAfterTheLastStroke = 0.10;
  left += pace_.gap().value_or(kAfterTheLastStroke * (elapsed + left));
  return elapsed + left > 0.0 ? std::clamp(elapsed / (elapsed + left), 0.0, 1.0) : 0.0;
}

bool ArmPainter::twin_paints() const {
  const CanvasSource source = arm_.canvas_source();
  return source == CanvasSource::none || source == CanvasSource::posted;
}

cv::Mat ArmPainter::to_target_grid(const CanvasView& view) const {
  if (view.bgr.empty() || view.bgr.type() != CV_8UC3 || !(view.px_per_mm > 0.0)) {
    throw std::runtime_error("arm '" + arm_.spec() + "' sensed no usable canvas image");
  }
  // Image pixel (x, y) lies at canvas mm mapping.to_canvas(x, y); the view has its pixel centres
  // at (i + 0.5) / px_per_mm.
  const double scale = mapping_.mm_per_px * view.px_per_mm;
  const double ox = (mapping_.offset_mm.x + 0.5 * mapping_.mm_per_px) * view.px_per_mm - 0.5;
  const double oy = (mapping_.offset_mm.y + 0.5 * mapping_.mm_per_px) * view.px_per_mm - 0.5;
  const cv::Matx23d image_to_view(scale, 0.0, ox, 0.0, scale, oy);
  cv::Mat out;
  cv::warpAffine(view.bgr, out, image_to_view, target_.mask.size(),
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  return out;
}

cv::Mat ArmPainter::live_bgr() {
  if (arm_.canvas_source() != CanvasSource::rendered) return twin_.to_bgr();
  return to_target_grid(arm_.sense_canvas());
}

cv::Mat ArmPainter::round_bgr(int round) {
  const auto end_feedback = [&](const std::string& why) {
    feedback_ended_ = true;
    feedback_end_reason_ = why;
    ctx_.log(LogLevel::warning, "round " + std::to_string(round) + ": " + why +
                                    "; the feedback loop ends with the rounds painted so far");
    return twin_.to_bgr();
  };
  switch (arm_.canvas_source()) {
    case CanvasSource::rendered:
      return to_target_grid(arm_.sense_canvas());
    case CanvasSource::camera:
      try {
        return to_target_grid(arm_.sense_canvas());
      } catch (const perception::CanvasNotFound& e) {
        return end_feedback(std::string("the canvas camera's photo: ") + e.what());
      } catch (const robot::CameraError& e) {
        return end_feedback(e.what());
      }
    case CanvasSource::posted:
      // After the last round no photo is needed: nothing would be planned from it.
      if (round + 1 >= options_.total_rounds) break;
      if (auto view = await_posted_canvas(round + 1)) return to_target_grid(*view);
      return end_feedback("no canvas photo was posted within " +
                          std::to_string(options_.canvas_wait.count() / 1000) + " s");
    case CanvasSource::none:
      break;
  }
  return twin_.to_bgr();
}

std::optional<CanvasView> ArmPainter::await_posted_canvas(int round) {
  CanvasInbox* inbox = arm_.canvas_inbox();
  if (inbox == nullptr) throw std::logic_error("arm '" + arm_.spec() + "' has no canvas inbox");
  std::string ids;
  for (const int id : inbox->options().layout.marker_ids)
    ids += (ids.empty() ? "" : ", ") + std::to_string(id);
  const CanvasRequest request{round,
                              "waiting for a photo of the canvas for feedback round " +
                                  std::to_string(round) + "; markers " + ids + " must be visible",
                              std::chrono::duration<double>(options_.canvas_wait).count()};
  inbox->open(round);
  struct Closer {
    CanvasInbox& inbox;
    ~Closer() { inbox.close(); }
  } closer{*inbox};
  ctx_.canvas_requested(request);
  const auto deadline = std::chrono::steady_clock::now() + options_.canvas_wait;
  try {
    while (true) {
      if (ctx_.pause_requested()) {
        ctx_.checkpoint();  // holds while paused; a resumed job asks again
        ctx_.canvas_requested(request);
      }
      ctx_.checkpoint();  // throws JobCancelled
      const auto now = std::chrono::steady_clock::now();
      if (now >= deadline) break;
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now);
      if (auto photo = inbox->take(std::min(options_.canvas_poll, left))) {
        ++canvas_photos_;
        const std::string k = std::to_string(round);
        ctx_.write_image("canvas_photo_round_" + k + ".jpg", photo->photo);
        // What the job saw, in the canvas frame at the sensing resolution.
        ctx_.write_image("canvas_seen_round_" + k + ".png", photo->view.bgr);
        const CanvasReceipt receipt{round, photo->photo.cols, photo->photo.rows,
                                    photo->reprojection_rms_px};
        ctx_.canvas_received(&receipt);
        return photo->view;
      }
    }
  } catch (const JobCancelled&) {
    ctx_.canvas_received(nullptr);
    throw;
  }
  ctx_.canvas_received(nullptr);
  return std::nullopt;
}

planning::SensedCanvas ArmPainter::paint(const planning::PaintSchedule& schedule, int round) {
  ctx_.checkpoint();  // between rounds: waits while paused, throws JobCancelled
  const planning::Trajectory trajectory =
      planning::build_trajectory(schedule, mapping_, options_.tool);
  const RoundRun run = execute_round(schedule, trajectory, round);
  end_round(run, round);
  if (twin_paints()) {
    planning::execute(schedule, target_.palette, twin_);
  }
  return sense_round(round);
}

ArmPainter::RoundRun ArmPainter::execute_round(const planning::PaintSchedule& schedule,
                                               const planning::Trajectory& trajectory, int round) {
  const int planned = trajectory.stroke_count();
  robot::ArmDriver& driver = arm_.driver();
  const double controller_start = driver.state().controller_time_s;
  const auto wall_start = std::chrono::steady_clock::now();
  const std::string what = "round " + std::to_string(round) + ": ";
  std::atomic<int> done_in_round{0};
  const int done_before = strokes_done_before_;
  const int total = strokes_planned_before_ + planned;
  if (round == 0) {
    round0_strokes_ = planned;
  }
  pace_.round_started(wall_start, round > 0);
  // Dips and washes of this round before each stroke (schedule events come in stroke order).
  const auto trips_before = [&](int stroke) {
    return static_cast<int>(
        std::count_if(schedule.events.begin(), schedule.events.end(),
                      [&](const planning::PaintEvent& e) { return e.before_stroke <= stroke; }));
  };
  const int trips = static_cast<int>(schedule.events.size());
  ArmStateSampler sampler(ctx_, options_.arm_state_interval);
  const auto sample = [&](const robot::ArmState& s) {
    sampler.offer(to_arm_state_event(s, done_before + done_in_round.load(), total));
  };
  // A held arm may send no samples (the simulated one does not step): then the watcher reads the
  // state itself, so watchers see it paused.
  const auto quiet_for = 2 * options_.arm_state_interval;
  ArmJobControl control(driver, ctx_, options_.hold, [&] {
    if (std::chrono::steady_clock::now() - sampler.last_offer() > quiet_for) {
      sample(driver.state());
    }
    sampler.flush_if_due();
  });

  robot::ExecuteCallbacks cb;
  cb.on_stroke_done = [&](const robot::StrokeProgress& p) {
    done_in_round = p.strokes_done;
    const int trips_done = trips_before(p.strokes_done - 1);
    pace_.progress(done_before + p.strokes_done, trips_done_before_ + trips_done);
    ctx_.progress(time_fraction(round, planned, p.strokes_done, trips, trips - trips_done),
                  what + "stroke " + std::to_string(p.strokes_done) + " of " +
                      std::to_string(p.strokes_total));
    if (arm_.canvas_source() == CanvasSource::rendered &&
        p.strokes_done % options_.snapshot_every_strokes == 0) {
      ctx_.snapshot(live_bgr());
    }
    control.between_strokes();
  };
  cb.on_planned = [&](double arm_seconds) { pace_.round_planned(arm_seconds); };
  cb.on_state = [&](const robot::ArmState& s) {
    pace_.arm_state(std::chrono::steady_clock::now(), s.stroke < 0, s.controller_time_s);
    sample(s);
    control.sampled(s.stroke < 0);  // between strokes: in a dip or a wash
  };
  RoundRun run;
  run.result = driver.execute(trajectory, cb);
  sample(driver.state());
  sampler.flush();
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  pace_.round_finished(std::chrono::steady_clock::now());
  trips_done_before_ += trips;
  run.controller_s = driver.state().controller_time_s - controller_start;
  run.planned = planned;
  run.stopped_for_cancel = control.stopped_for_cancel();
  return run;
}

void ArmPainter::end_round(const RoundRun& run, int round) {
  const robot::ExecutionResult& result = run.result;
  const auto executed = static_cast<int>(result.strokes_done.size());
  strokes_done_before_ += executed;
  strokes_planned_before_ += run.planned;
  nlohmann::json record = {{"round", round},
                           {"strokes_planned", run.planned},
                           {"strokes_executed", executed},
                           {"reconnects", result.reconnects},
                           {"sim_time_s", run.controller_s},
                           {"planned_duration_s", result.planned_duration_s},
                           {"wall_time_s", run.wall_s}};
  const std::string what = "round " + std::to_string(round) + ": ";
  const std::string painted =
      " (" + std::to_string(executed) + " of " + std::to_string(run.planned) + " strokes painted)";
  // A cancel whose stop the arm did not confirm is no cancel: the job fails saying so.
  if (!result.status.ok() && run.stopped_for_cancel && !result.motion_unconfirmed) {
    record["cancelled"] = true;
    rounds_.push_back(std::move(record));
    throw JobCancelled("in stage 'paint', " + what + "after " + std::to_string(executed) + " of " +
                       std::to_string(run.planned) + " strokes");
  }
  if (result.motion_unconfirmed) {
    // Not a failure like the others: a person has to look at the arm.
    throw ArmAlarm("arm '" + arm_.spec() + "' " + what + result.status.message + painted);
  }
  if (!result.status.ok()) {
    throw std::runtime_error("arm '" + arm_.spec() + "' " + what +
                             robot::to_string(result.status.code) + ": " + result.status.message +
                             painted);
  }
  rounds_.push_back(std::move(record));
}

planning::SensedCanvas ArmPainter::sense_round(int round) {
  const cv::Mat bgr = round_bgr(round);
  images_.push_back(bgr);
  ctx_.snapshot(bgr);
  planning::SensedCanvas sensed;
  sensed.lab = perception::bgr_to_lab(bgr);
  sensed.painted = painted_pixels(sensed.lab);
  if (const std::optional<cv::Mat> truth = arm_.simulated_canvas()) {
    const cv::Mat grid =
        to_target_grid({*truth, static_cast<double>(truth->cols) / mapping_.canvas_width_mm});
    sensed.truth_lab = perception::bgr_to_lab(grid);
    sensed.truth_painted = painted_pixels(sensed.truth_lab);
  }
  return sensed;
}

cv::Mat ArmPainter::painted_pixels(const cv::Mat& lab) const {
  const cv::Scalar paper(options_.paint.paper.L, options_.paint.paper.a, options_.paint.paper.b);
  cv::Mat diff;
  cv::absdiff(lab, paper, diff);
  diff = diff.mul(diff);
  cv::Mat channels[3];
  cv::split(diff, channels);
  cv::Mat distance;
  cv::sqrt(channels[0] + channels[1] + channels[2], distance);
  return distance > options_.paper_tolerance_delta_e;
}

nlohmann::json ArmPainter::execution_json() const {
  int planned = 0, executed = 0, reconnects = 0;
  double sim_s = 0.0, wall_s = 0.0, planned_s = 0.0;
  for (const auto& r : rounds_) {
    planned_s += r["planned_duration_s"].get<double>();
    planned += r["strokes_planned"].get<int>();
    executed += r["strokes_executed"].get<int>();
    reconnects += r["reconnects"].get<int>();
    sim_s += r["sim_time_s"].get<double>();
    wall_s += r["wall_time_s"].get<double>();
  }
  const robot::Capabilities caps = arm_.driver().capabilities();
  return {{"driver", arm_.spec()},
          {"driver_name", arm_.driver_name()},
          {"sensed", arm_.can_sense()},
          {"canvas_source", to_string(arm_.canvas_source())},
          {"canvas_photos", canvas_photos_},
          {"feedback_ended", feedback_end_reason_},
          {"min_footprint_radius_mm", caps.min_footprint_radius_mm},
          {"strokes_planned", planned},
          {"strokes_executed", executed},
          {"reconnects", reconnects},
          {"sim_time_s", sim_s},
          {"planned_duration_s", planned_s},
          {"wall_time_s", wall_s},
          {"real_time_factor", wall_s > 0.0 ? sim_s / wall_s : 0.0},
          {"rounds", rounds_}};
}

}  // namespace easel::pipeline::stages::detail
