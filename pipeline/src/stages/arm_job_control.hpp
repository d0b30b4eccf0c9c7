#pragma once
// Hands the job's pause and cancel on to the arm while ArmDriver::execute() runs (it blocks the
// job thread for a whole round, so StageContext::checkpoint() cannot be reached meanwhile).
//
// When the arm acts is the paint stage's `hold` parameter (HoldPolicy):
// * between_strokes (the default): the driver's callbacks mark the points between strokes (a
//   stroke finished, or the arm is in a dip or wash): there a cancel stops the arm
//   (ArmDriver::stop()) and a pending pause holds it (ArmDriver::pause()), so a cancel takes effect
//   between strokes and a pause before the next stroke begins. No brush is held on the canvas.
// * at_once: the watcher thread below holds (pause()) or stops (stop()) the arm within one of its
//   10 ms wakes of the request, mid-stroke if need be (the brush stays on the canvas meanwhile; a
//   resumed stroke continues from where it was held). It acts only once the driver has called back
//   at least once: execute() resets a driver's pause and stop flags as it starts, so a call before
//   that would be lost.
//
// The callbacks must not block (a real driver reads its links in them), so a small watcher thread
// does what waits: it tells the observer the job is paused, resumes the arm when the pause is
// withdrawn, and stops a held arm when the job is cancelled. It also calls `tick` about every 10 ms
// (the arm-state sampler flushes from there). A stop() the driver refuses is logged as a warning
// (once execute() has returned; the stage then ends as execute() says). Private to the pipeline's
// stages.

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "easel/pipeline/stage.hpp"
#include "easel/robot/arm_driver.hpp"

namespace easel::pipeline::stages::detail {

/// When a job's pause and cancel reach the arm (the paint stage's `hold` parameter).
enum class HoldPolicy { between_strokes, at_once };

/// "between_strokes" or "at_once"; std::invalid_argument naming the choices otherwise.
[[nodiscard]] HoldPolicy hold_policy_from_string(const std::string& text);
[[nodiscard]] std::string to_string(HoldPolicy policy);

class ArmJobControl {
 public:
  /// Starts the watcher. `tick` (optional) runs on the watcher thread.
  ArmJobControl(robot::ArmDriver& driver, StageContext& ctx, HoldPolicy policy,
                std::function<void()> tick = {});
  /// Stops the watcher; a pause it had reported is reported over.
  ~ArmJobControl();
  ArmJobControl(const ArmJobControl&) = delete;
  ArmJobControl& operator=(const ArmJobControl&) = delete;

  /// From the driver's callbacks, at a point between two strokes.
  void between_strokes();
  /// From the driver's on_state callback: `between` when the arm is between strokes (a dip, a
  /// wash, after the last stroke).
  void sampled(bool between);
  /// A cancel stopped the arm (execute() then returns ErrorCode::preempted).
  [[nodiscard]] bool stopped_for_cancel() const;

 private:
  void watch();
  /// at_once: holds or stops a running arm that is not held yet. Called with the lock held.
  void act_at_once();
  void stop_for_cancel();  // with the lock held

  robot::ArmDriver& driver_;
  StageContext& ctx_;
  HoldPolicy policy_;
  std::function<void()> tick_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::atomic<bool> running_{false};  // the driver has called back: execute() is under way
  bool done_ = false;
  bool arm_paused_ = false;  // held by us (between strokes, or mid-stroke with at_once)
  bool reported_ = false;    // the observer heard on_pause(true) for the hold
  bool stopped_ = false;
  std::string stop_refused_;  // what stop() said when it refused
  std::thread watcher_;       // last: starts once everything above exists
};

}  // namespace easel::pipeline::stages::detail
