#include "job_reporter.hpp"

#include <algorithm>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <vector>

namespace easel::server {

using protocol::JobState;

void JobReporter::note_seq(const FramePtr& frame) {
  to_.records.mutate(
      id_, [&](protocol::Job& j) { j.last_seq = frame->seq; }, false);
}

void JobReporter::on_stage(const pipeline::StageEvent& e) {
  const bool finished =
      e.status == pipeline::StageStatus::succeeded || e.status == pipeline::StageStatus::skipped;
  index_ = e.index;
  count_ = std::max(1, e.count);
  // Listed, and stored, before the event goes out: a client (of any node) fetches an artifact
  // as soon as it hears of it, and the artifacts route serves only what the job lists.
  if (!e.artifacts.empty()) {
    to_.records.mutate(
        id_, [&](protocol::Job& j) { merge_artifacts(j, e.artifacts); }, true);
  }
  auto frame = to_.hub.publish(
      id_, protocol::StageEventData{e.stage, e.index, e.count, pipeline::to_string(e.status), e.ms,
                                    e.artifacts, e.message});
  if (e.status == pipeline::StageStatus::succeeded) {
    to_.metrics.observe_stage(e.stage, e.ms / 1000.0);
    to_.stage_durations.record(e.index, e.stage, e.ms / 1000.0);
  }
  to_.records.mutate(
      id_,
      [&](protocol::Job& j) {
        j.stage = e.stage;
        j.stage_index = e.index;
        j.stage_count = e.count;
        j.progress = (e.index + (finished ? 1.0 : 0.0)) / count_;
        merge_artifacts(j, e.artifacts);
        j.last_seq = frame->seq;
      },
      true,
      [&](StageClock& clock) {
        if (e.status == pipeline::StageStatus::running) {
          clock = {e.index, e.stage, std::chrono::steady_clock::now(), 0.0, std::nullopt};
        } else if (finished) {
          clock.fraction = 1.0;
        }
      });
  if (e.status == pipeline::StageStatus::failed && e.detail != e.message) {
    // The job's clients read e.message; the library's source locations are for the operator.
    std::fprintf(stderr, "easel: job %s: stage %s failed: %s\n", id_.c_str(), e.stage.c_str(),
                 e.detail.c_str());
  }
}

void JobReporter::on_progress(const std::string& stage, double fraction,
                              const std::string& message) {
  fraction = std::clamp(fraction, 0.0, 1.0);
  const double job_progress = (index_ + fraction) / count_;
  auto frame =
      to_.hub.publish(id_, protocol::ProgressEventData{stage, fraction, job_progress, message});
  to_.records.mutate(
      id_,
      [&](protocol::Job& j) {
        j.progress = job_progress;
        j.last_seq = frame->seq;
      },
      false,
      [&](StageClock& clock) {
        clock.fraction = fraction;
        clock.reported = std::chrono::steady_clock::now();
      });
}

void JobReporter::on_snapshot(const std::string& stage, const cv::Mat& bgr) {
  const auto now = std::chrono::steady_clock::now();
  if (bgr.empty() || now - last_snapshot_ < to_.snapshot_interval) {
    return;
  }
  last_snapshot_ = now;
  std::vector<unsigned char> png;
  // Fast compression: the live view values latency over bytes.
  if (!cv::imencode(".png", bgr, png, {cv::IMWRITE_PNG_COMPRESSION, 1})) {
    return;
  }
  note_seq(to_.hub.publish_snapshot(id_, stage, std::string(png.begin(), png.end()), bgr.cols,
                                    bgr.rows));
}

void JobReporter::on_log(pipeline::LogLevel level, const std::string& message) {
  note_seq(to_.hub.publish(id_, protocol::LogEventData{pipeline::to_string(level), message}));
}

// The job thread reached a checkpoint with a pause pending (paused) or left it (resumed).
void JobReporter::on_pause(const std::string& /*stage*/, bool paused) {
  const auto control = to_.records.control(id_);
  bool changed = false;
  const auto job = to_.records.mutate(
      id_,
      [&](protocol::Job& j) {
        if (control->cancelled()) {
          return;
        }
        // Checked under the records' lock, after resume() withdrew the pause or before it saw
        // it: both orders end in the state the control says.
        if (paused && control->paused() &&
            (j.state == JobState::running || j.state == JobState::awaiting_canvas)) {
          // A job paused while awaiting a canvas photo asks for it again once resumed.
          j.state = JobState::paused;
          changed = true;
        } else if (!paused && j.state == JobState::paused) {
          j.state = JobState::running;
          changed = true;
        }
      },
      false);
  if (changed) {
    to_.records.persist_or_keep(job);
    to_.events.publish_state(job);
  }
}

void JobReporter::on_canvas_requested(const std::string& /*stage*/,
                                      const pipeline::CanvasRequest& r) {
  const std::string message = "post a photo of the canvas to POST /v1/jobs/" + id_ +
                              "/canvas; markers 0-3 must be visible (" + r.message + ")";
  auto frame =
      to_.hub.publish(id_, protocol::CanvasRequestedEventData{r.round, message, r.timeout_s});
  canvas_wait_changed(true, frame->seq);
  on_log(pipeline::LogLevel::info, message);
}

void JobReporter::on_canvas_received(const std::string& /*stage*/,
                                     const pipeline::CanvasReceipt* receipt) {
  std::uint64_t seq = 0;
  if (receipt != nullptr) {
    seq = to_.hub
              .publish(id_, protocol::CanvasReceivedEventData{receipt->round, receipt->width,
                                                              receipt->height,
                                                              receipt->reprojection_rms_px})
              ->seq;
  }
  canvas_wait_changed(false, seq);
}

// Already thinned to <= 10 Hz by the paint stage (latest wins there too): limiting again here
// could drop the last sample of a quiet spell (the arm paused, a round finished).
void JobReporter::on_arm_state(const std::string& /*stage*/, const pipeline::ArmStateEvent& e) {
  note_seq(to_.events.publish_arm(
      id_, protocol::ArmEventData{e.state, e.stroke, e.strokes_done, e.strokes_total, e.joints_rad,
                                  e.tool_mm, e.tool_rotation, e.force_n}));
}

void JobReporter::canvas_wait_changed(bool waiting, std::uint64_t seq) {
  bool changed = false;
  const auto job = to_.records.mutate(
      id_,
      [&](protocol::Job& j) {
        if (seq != 0) {
          j.last_seq = seq;
        }
        if (waiting && j.state == JobState::running) {
          j.state = JobState::awaiting_canvas;
          changed = true;
        } else if (!waiting && j.state == JobState::awaiting_canvas) {
          j.state = JobState::running;
          changed = true;
        }
      },
      true);
  if (changed) {
    to_.events.publish_state(job);
  }
}

}  // namespace easel::server
