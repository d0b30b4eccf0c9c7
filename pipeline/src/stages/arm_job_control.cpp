#include "stages/arm_job_control.hpp"

#include <chrono>
#include <stdexcept>

namespace easel::pipeline::stages::detail {

HoldPolicy hold_policy_from_string(const std::string& text) {
  if (text == "between_strokes") {
    return HoldPolicy::between_strokes;
  }
  if (text == "at_once") {
    return HoldPolicy::at_once;
  }
  throw std::invalid_argument("'" + text + "' is not one of between_strokes, at_once");
}

std::string to_string(HoldPolicy policy) {
  return policy == HoldPolicy::at_once ? "at_once" : "between_strokes";
}

ArmJobControl::ArmJobControl(robot::ArmDriver& driver, StageContext& ctx, HoldPolicy policy,
                             std::function<void()> tick)
    : driver_(driver), ctx_(ctx), policy_(policy), tick_(std::move(tick)), watcher_([this] {
        watch();
      }) {}

ArmJobControl::~ArmJobControl() {
  {
    const std::lock_guard lock(mutex_);
    done_ = true;
  }
  wake_.notify_all();
  watcher_.join();
  // execute() returned while the arm was held (a driver error): the job is no longer waiting.
  if (reported_) {
    ctx_.report_pause(false);
  }
  if (!stop_refused_.empty()) {
    ctx_.log(LogLevel::warning, "the arm refused to stop for the cancel (" + stop_refused_ + ")");
  }
}

void ArmJobControl::between_strokes() {
  running_ = true;
  // at_once: the watcher does it all, and the driver's thread never waits for its lock (the
  // watcher may be in a driver call that blocks, e.g. a UR dashboard command).
  if (policy_ == HoldPolicy::at_once) {
    return;
  }
  const std::lock_guard lock(mutex_);
  if (stopped_) {
    return;
  }
  if (ctx_.cancel_requested()) {
    stop_for_cancel();  // execute() returns preempted; the strokes done so far stay painted
    wake_.notify_all();
    return;
  }
  if (!arm_paused_ && ctx_.pause_requested() && driver_.pause().ok()) {
    arm_paused_ = true;
    wake_.notify_all();
  }
}

void ArmJobControl::sampled(bool between) {
  running_ = true;
  if (between) {
    between_strokes();
  }
}

bool ArmJobControl::stopped_for_cancel() const {
  const std::lock_guard lock(mutex_);
  return stopped_;
}

void ArmJobControl::stop_for_cancel() {
  stopped_ = true;
  if (const robot::Status s = driver_.stop(); !s.ok()) {
    stop_refused_ = robot::to_string(s.code) + ": " + s.message;  // logged by the destructor
  }
}

void ArmJobControl::act_at_once() {
  if (!running_ || stopped_ || arm_paused_) {
    return;
  }
  if (ctx_.cancel_requested()) {
    stop_for_cancel();  // mid-stroke: the stroke stays as far as it was painted
  } else if (ctx_.pause_requested() && driver_.pause().ok()) {
    arm_paused_ = true;  // a refused pause (the round just ended) is tried again next wake
  }
}

void ArmJobControl::watch() {
  std::unique_lock lock(mutex_);
  while (!done_) {
    wake_.wait_for(lock, std::chrono::milliseconds(10));
    if (done_) {
      break;
    }
    if (tick_) {
      lock.unlock();
      tick_();
      lock.lock();
    }
    if (policy_ == HoldPolicy::at_once) {
      act_at_once();
    }
    if (!arm_paused_) {
      continue;
    }
    // Observer calls happen without the lock: the server's observer takes its own locks.
    if (!reported_) {
      reported_ = true;
      lock.unlock();
      ctx_.report_pause(true);
      lock.lock();
    }
    if (ctx_.cancel_requested()) {
      arm_paused_ = false;
      stop_for_cancel();  // also releases the hold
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
