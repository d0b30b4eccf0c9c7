#pragma once
// One job's run as the server sees it: the pipeline's callbacks (on the job's worker thread)
// turned into hub events and the job's record — its stage, progress, artifacts and ETA, and the
// states a run passes through by itself (paused at a checkpoint, awaiting a canvas photo).
//
// No lock of its own: the record's changes are JobRecords::mutate's, under its lock.

#include <chrono>
#include <cstdint>
#include <string>

#include "easel/pipeline/observer.hpp"
#include "eta.hpp"
#include "event_hub.hpp"
#include "job_events.hpp"
#include "job_records.hpp"
#include "metrics.hpp"

namespace easel::server {

/// What a JobReporter reports to.
struct ReportTargets {
  JobRecords& records;
  JobEvents& events;
  EventHub& hub;
  Metrics& metrics;
  StageDurations& stage_durations;
  std::chrono::milliseconds snapshot_interval;
};

class JobReporter final : public pipeline::Observer {
 public:
  JobReporter(const ReportTargets& to, std::string id) : to_(to), id_(std::move(id)) {}

  void on_stage(const pipeline::StageEvent& e) override;
  void on_progress(const std::string& stage, double fraction, const std::string& message) override;
  void on_snapshot(const std::string& stage, const cv::Mat& bgr) override;
  void on_log(pipeline::LogLevel level, const std::string& message) override;
  void on_pause(const std::string& stage, bool paused) override;
  void on_canvas_requested(const std::string& stage, const pipeline::CanvasRequest& r) override;
  void on_canvas_received(const std::string& stage,
                          const pipeline::CanvasReceipt* receipt) override;
  void on_arm_state(const std::string& stage, const pipeline::ArmStateEvent& e) override;

 private:
  /// The paint stage began (`waiting`) or stopped waiting for a posted canvas photo; `seq` is the
  /// canvas event's (0: none was published).
  void canvas_wait_changed(bool waiting, std::uint64_t seq);
  /// The last event's seq becomes the job's.
  void note_seq(const FramePtr& frame);

  ReportTargets to_;
  std::string id_;
  int index_ = 0;
  int count_ = 1;
  std::chrono::steady_clock::time_point last_snapshot_{};
};

}  // namespace easel::server
