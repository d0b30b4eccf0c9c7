#pragma once
// What a running job tells the outside world. The CLI prints it; the server streams it.
// Callbacks come from the thread that runs the job; an implementation that hands events to other
// threads copies what it needs.

#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace easel::pipeline {

enum class StageStatus { pending, running, succeeded, failed, skipped };
[[nodiscard]] const char* to_string(StageStatus s);

struct StageEvent {
  std::string stage;
  int index = 0;  ///< position of the stage in the job, 0-based
  int count = 0;  ///< number of stages in the job
  StageStatus status = StageStatus::pending;
  double ms = 0.0;                     ///< wall time, when finished
  std::vector<std::string> artifacts;  ///< files written, when finished
  std::string message;                 ///< the reason, when failed; why, when skipped
  /// When failed: the error's whole text, with what a library adds (OpenCV's version, source file
  /// and line) — for the operator's log, not for the job's clients.
  std::string detail;
};

/// A sample of the arm while a stage paints with it: robot::ArmState in plain terms (observers need
/// no robot headers), plus the job's stroke count.
struct ArmStateEvent {
  std::string state;  ///< robot::to_string(DriverState): "executing", "paused", "idle", ...
  int stroke = -1;    ///< stroke of the current round's plan in progress; −1 during dips, washes
  int strokes_done = 0;             ///< strokes painted in this job so far, every round included
  int strokes_total = 0;            ///< strokes planned in the rounds started so far
  std::vector<double> joints_rad;   ///< empty when unknown
  std::array<double, 3> tool_mm{};  ///< tool tip, robot base frame
  std::array<double, 3> tool_rotation{};  ///< axis·angle (rad), robot base frame
  double force_n = 0.0;                   ///< norm of the force part of the tool wrench
};

/// The paint stage waits for a posted photo of the canvas (its arm's canvas source is `posted`).
struct CanvasRequest {
  int round = 0;  ///< the feedback round the photo is for (1: after the open-loop plan)
  std::string message;
  double timeout_s = 0.0;  ///< the feedback loop ends after this long without a photo
};

/// A posted canvas photo was located and taken.
struct CanvasReceipt {
  int round = 0;
  int width = 0;  ///< of the photo
  int height = 0;
  double reprojection_rms_px = 0.0;
};

enum class LogLevel { debug, info, warning, error };
[[nodiscard]] const char* to_string(LogLevel l);

class Observer {
 public:
  virtual ~Observer() = default;
  virtual void on_stage(const StageEvent& /*event*/) {}
  /// `fraction` in [0, 1] of the current stage.
  virtual void on_progress(const std::string& /*stage*/, double /*fraction*/,
                           const std::string& /*message*/) {}
  /// A picture of the work in progress (canvas), 8-bit BGR.
  virtual void on_snapshot(const std::string& /*stage*/, const cv::Mat& /*bgr*/) {}
  virtual void on_log(LogLevel /*level*/, const std::string& /*message*/) {}
  /// The job reached a checkpoint while a pause was asked for and now waits (`paused` true), or
  /// it was resumed or cancelled there (`paused` false). `stage` is where it waits.
  /// Also when the paint stage holds the arm between strokes: that report comes from the stage's
  /// helper thread while the job thread waits inside the arm's execute().
  virtual void on_pause(const std::string& /*stage*/, bool /*paused*/) {}
  /// The arm's state while `stage` paints with it, at most ten times a second (latest wins: a
  /// sample that comes too soon replaces the pending one). May come from the paint stage's helper
  /// thread.
  virtual void on_arm_state(const std::string& /*stage*/, const ArmStateEvent& /*state*/) {}
  /// The job now waits for a canvas photo (again, after a pause while it waited).
  virtual void on_canvas_requested(const std::string& /*stage*/, const CanvasRequest& /*r*/) {}
  /// It took one; `receipt` is null when it stopped waiting without (timeout, cancel).
  virtual void on_canvas_received(const std::string& /*stage*/, const CanvasReceipt* /*receipt*/) {}
};

/// Forwards every event to several observers.
class FanOutObserver final : public Observer {
 public:
  void add(Observer& o) { targets_.push_back(&o); }
  void on_stage(const StageEvent& e) override;
  void on_progress(const std::string& stage, double fraction, const std::string& message) override;
  void on_snapshot(const std::string& stage, const cv::Mat& bgr) override;
  void on_log(LogLevel level, const std::string& message) override;
  void on_pause(const std::string& stage, bool paused) override;
  void on_arm_state(const std::string& stage, const ArmStateEvent& state) override;
  void on_canvas_requested(const std::string& stage, const CanvasRequest& request) override;
  void on_canvas_received(const std::string& stage, const CanvasReceipt* receipt) override;

 private:
  std::vector<Observer*> targets_;
};

}  // namespace easel::pipeline
