#include "stages/arm_state_sampler.hpp"

#include <thread>

namespace easel::pipeline::stages::detail {

ArmStateEvent to_arm_state_event(const robot::ArmState& s, int strokes_done, int strokes_total) {
  ArmStateEvent e;
  e.state = robot::to_string(s.driver_state);
  e.stroke = s.stroke;
  e.strokes_done = strokes_done;
  e.strokes_total = strokes_total;
  e.joints_rad = s.joints_rad;
  for (int i = 0; i < 3; ++i) {
    e.tool_mm[static_cast<std::size_t>(i)] = s.tool_position_mm[i];
    e.tool_rotation[static_cast<std::size_t>(i)] = s.tool_rotation_vector[i];
  }
  e.force_n = Eigen::Vector3d(s.wrench[0], s.wrench[1], s.wrench[2]).norm();
  return e;
}

ArmStateSampler::ArmStateSampler(StageContext& ctx, Clock::duration interval)
    : ctx_(ctx), interval_(interval) {}

void ArmStateSampler::offer(ArmStateEvent event) {
  std::unique_lock lock(mutex_);
  const auto now = Clock::now();
  last_offer_ = now;
  pending_ = std::move(event);
  if (now - last_sent_ >= interval_) send(lock);
}

void ArmStateSampler::flush_if_due() {
  std::unique_lock lock(mutex_);
  if (pending_ && Clock::now() - last_sent_ >= interval_) send(lock);
}

void ArmStateSampler::flush() {
  std::unique_lock lock(mutex_);
  if (!pending_) return;
  const auto due = last_sent_ + interval_;
  if (Clock::now() < due) {
    lock.unlock();
    std::this_thread::sleep_until(due);
    lock.lock();
    if (!pending_) return;  // the watcher's flush_if_due() sent it meanwhile
  }
  send(lock);
}

ArmStateSampler::Clock::time_point ArmStateSampler::last_offer() const {
  const std::lock_guard lock(mutex_);
  return last_offer_;
}

void ArmStateSampler::send(std::unique_lock<std::mutex>& /*held*/) {
  last_sent_ = Clock::now();
  const ArmStateEvent event = std::move(*pending_);
  pending_.reset();
  ctx_.arm_state(event);
}

}  // namespace easel::pipeline::stages::detail
