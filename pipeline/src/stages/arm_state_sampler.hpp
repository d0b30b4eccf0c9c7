#pragma once
// The arm's state samples (hundreds a second from a driver) thinned to what watchers need: at most
// one ArmStateEvent per `interval`, latest wins (a sample that comes too soon replaces the pending
// one, which goes out once the interval has passed), so the last state before a quiet spell is
// never lost. Private to the pipeline's stages.

#include <chrono>
#include <mutex>
#include <optional>

#include "easel/pipeline/stage.hpp"
#include "easel/robot/arm_driver.hpp"

namespace easel::pipeline::stages::detail {

/// robot::ArmState in the observer's terms; `strokes_done` / `strokes_total` are the job's.
[[nodiscard]] ArmStateEvent to_arm_state_event(const robot::ArmState& state, int strokes_done,
                                               int strokes_total);

class ArmStateSampler {
 public:
  using Clock = std::chrono::steady_clock;
  ArmStateSampler(StageContext& ctx, Clock::duration interval);

  /// Any thread. Sends at once when the interval has passed since the last one, else keeps it.
  void offer(ArmStateEvent event);
  /// Sends the pending sample when its time has come (called periodically).
  void flush_if_due();
  /// Waits for the interval if needed and sends the pending sample (end of a round).
  void flush();
  /// When the last offer() was (a driver that holds the arm may send no samples).
  [[nodiscard]] Clock::time_point last_offer() const;

 private:
  void send(std::unique_lock<std::mutex>& lock);  // the pending one, now

  StageContext& ctx_;
  Clock::duration interval_;
  mutable std::mutex mutex_;  // also serialises the observer calls, so they stay in order
  std::optional<ArmStateEvent> pending_;
  Clock::time_point last_sent_{};
  Clock::time_point last_offer_{};
};

}  // namespace easel::pipeline::stages::detail
