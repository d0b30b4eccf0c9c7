#include "stages/arm_job_control.hpp"

#include <chrono>

namespace easel::pipeline::stages::detail {

ArmJobControl::ArmJobControl(robot::ArmDriver& driver, StageContext& ctx,
                             std::function<void()> tick)
    : driver_(driver), ctx_(ctx), tick_(std::move(tick)), watcher_([this] { watch(); }) {}

ArmJobControl::~ArmJobControl() {
  {
    const std::lock_guard lock(mutex_);
    done_ = true;
  }
  wake_.notify_all();
  watcher_.join();
  // execute() returned while the arm was held (a driver error): the job is no longer waiting.
  if (reported_) ctx_.report_pause(false);
}

void ArmJobControl::between_strokes() {
  const std::lock_guard lock(mutex_);
  if (stopped_) return;
  if (ctx_.cancel_requested()) {
    stopped_ = true;
    (void)driver_.stop();  // execute() returns preempted; the strokes done so far stay painted
    wake_.notify_all();
    return;
  }
  if (!arm_paused_ && ctx_.pause_requested() && driver_.pause().ok()) {
    arm_paused_ = true;
    wake_.notify_all();
  }
}

bool ArmJobControl::stopped_for_cancel() const {
  const std::lock_guard lock(mutex_);
  return stopped_;
}

void ArmJobControl::watch() {
  std::unique_lock lock(mutex_);
  while (!done_) {
    wake_.wait_for(lock, std::chrono::milliseconds(10));
    if (done_) break;
    if (tick_) {
      lock.unlock();
      tick_();
      lock.lock();
    }
    if (!arm_paused_) continue;
    // Observer calls happen without the lock: the server's observer takes its own locks.
    if (!reported_) {
      reported_ = true;
      lock.unlock();
      ctx_.report_pause(true);
      lock.lock();
    }
    if (ctx_.cancel_requested()) {
      stopped_ = true;
      arm_paused_ = false;
      (void)driver_.stop();  // also releases the hold
    } else if (!ctx_.pause_requested()) {
      arm_paused_ = false;
      (void)driver_.resume();
    } else {
      continue;
    }
    reported_ = false;
    lock.unlock();
    ctx_.report_pause(false);
    lock.lock();
  }
}

}  // namespace easel::pipeline::stages::detail
