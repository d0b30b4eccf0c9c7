#include "easel/pipeline/job_control.hpp"

namespace easel::pipeline {

bool JobControl::request_pause() {
  const std::lock_guard lock(mutex_);
  if (pause_ || cancel_) return false;
  pause_ = true;
  return true;
}

bool JobControl::resume() {
  {
    const std::lock_guard lock(mutex_);
    if (!pause_) return false;
    pause_ = false;
  }
  changed_.notify_all();
  return true;
}

void JobControl::request_cancel() {
  {
    const std::lock_guard lock(mutex_);
    cancel_ = true;
  }
  changed_.notify_all();
}

bool JobControl::paused() const {
  const std::lock_guard lock(mutex_);
  return pause_;
}

bool JobControl::cancelled() const {
  const std::lock_guard lock(mutex_);
  return cancel_;
}

bool JobControl::waiting() const {
  const std::lock_guard lock(mutex_);
  return waiting_;
}

bool JobControl::wait_while_paused() {
  std::unique_lock lock(mutex_);
  waiting_ = true;
  changed_.wait(lock, [this] { return !pause_ || cancel_; });
  waiting_ = false;
  return !cancel_;
}

}  // namespace easel::pipeline
