#pragma once
// Hands the job's pause and cancel on to the arm while ArmDriver::execute() runs (it blocks the
// job thread for a whole round, so StageContext::checkpoint() cannot be reached meanwhile).
//
// The driver's callbacks mark the points between strokes (a stroke finished, or the arm is in a
// dip or wash): there a cancel stops the arm (ArmDriver::stop()) and a pending pause holds it
// (ArmDriver::pause()), so a cancel takes effect between strokes and a pause before the next
// stroke begins. The callbacks must not block (a real driver reads its links in them), so a small
// watcher thread does what waits: it tells the observer the job is paused, resumes the arm when
// the pause is withdrawn, and stops a held arm when the job is cancelled. It also calls `tick`
// about every 10 ms (the arm-state sampler flushes from there). Private to the pipeline's stages.

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

#include "easel/pipeline/stage.hpp"
#include "easel/robot/arm_driver.hpp"

namespace easel::pipeline::stages::detail {

class ArmJobControl {
 public:
  /// Starts the watcher. `tick` (optional) runs on the watcher thread.
  ArmJobControl(robot::ArmDriver& driver, StageContext& ctx, std::function<void()> tick = {});
  /// Stops the watcher; a pause it had reported is reported over.
  ~ArmJobControl();
  ArmJobControl(const ArmJobControl&) = delete;
  ArmJobControl& operator=(const ArmJobControl&) = delete;

  /// From the driver's callbacks, at a point between two strokes.
  void between_strokes();
  /// A cancel stopped the arm (execute() then returns ErrorCode::preempted).
  [[nodiscard]] bool stopped_for_cancel() const;

 private:
  void watch();

  robot::ArmDriver& driver_;
  StageContext& ctx_;
  std::function<void()> tick_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  bool arm_paused_ = false;  // held by us at a point between strokes
  bool reported_ = false;    // the observer heard on_pause(true) for the hold
  bool stopped_ = false;
  std::thread watcher_;  // last: starts once everything above exists
};

}  // namespace easel::pipeline::stages::detail
