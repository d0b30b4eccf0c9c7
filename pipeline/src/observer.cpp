#include "easel/pipeline/observer.hpp"

namespace easel::pipeline {

const char* to_string(StageStatus s) {
  switch (s) {
    case StageStatus::pending:
      return "pending";
    case StageStatus::running:
      return "running";
    case StageStatus::succeeded:
      return "succeeded";
    case StageStatus::failed:
      return "failed";
    case StageStatus::skipped:
      return "skipped";
  }
  return "unknown";
}

const char* to_string(LogLevel l) {
  switch (l) {
    case LogLevel::debug:
      return "debug";
    case LogLevel::info:
      return "info";
    case LogLevel::warning:
      return "warning";
    case LogLevel::error:
      return "error";
  }
  return "unknown";
}

void FanOutObserver::on_stage(const StageEvent& e) {
  for (auto* t : targets_)
    t->on_stage(e);
}
void FanOutObserver::on_progress(const std::string& stage, double fraction,
                                 const std::string& message) {
  for (auto* t : targets_)
    t->on_progress(stage, fraction, message);
}
void FanOutObserver::on_snapshot(const std::string& stage, const cv::Mat& bgr) {
  for (auto* t : targets_)
    t->on_snapshot(stage, bgr);
}
void FanOutObserver::on_log(LogLevel level, const std::string& message) {
  for (auto* t : targets_)
    t->on_log(level, message);
}

void FanOutObserver::on_pause(const std::string& stage, bool paused) {
  for (auto* t : targets_)
    t->on_pause(stage, paused);
}

void FanOutObserver::on_arm_state(const std::string& stage, const ArmStateEvent& state) {
  for (auto* t : targets_)
    t->on_arm_state(stage, state);
}

void FanOutObserver::on_canvas_requested(const std::string& stage, const CanvasRequest& request) {
  for (auto* t : targets_)
    t->on_canvas_requested(stage, request);
}

void FanOutObserver::on_canvas_received(const std::string& stage, const CanvasReceipt* receipt) {
  for (auto* t : targets_)
    t->on_canvas_received(stage, receipt);
}

}  // namespace easel::pipeline
