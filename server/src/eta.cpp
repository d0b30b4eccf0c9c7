#include "eta.hpp"

#include <algorithm>

namespace easel::server {

void StageDurations::record(int index, const std::string& name, double seconds) {
  if (!(seconds >= 0.0)) {
    return;
  }
  const std::lock_guard lock(mutex_);
  order_[index] = name;
  Sum& s = sums_[name];
  s.seconds += seconds;
  ++s.count;
}

std::optional<double> StageDurations::mean(const std::string& name) const {
  const std::lock_guard lock(mutex_);
  const auto it = sums_.find(name);
  if (it == sums_.end() || it->second.count == 0) {
    return std::nullopt;
  }
  return it->second.seconds / it->second.count;
}

double StageDurations::after(int index) const {
  const std::lock_guard lock(mutex_);
  double total = 0.0;
  for (auto it = order_.upper_bound(index); it != order_.end(); ++it) {
    const auto s = sums_.find(it->second);
    if (s != sums_.end() && s->second.count > 0) {
      total += s->second.seconds / s->second.count;
    }
  }
  return total;
}

std::optional<double> estimate_eta(const StageClock& clock, const StageDurations& history,
                                   SteadyTime now, double min_fraction) {
  if (clock.index < 0) {
    return std::nullopt;
  }
  const auto seconds = [](SteadyTime from, SteadyTime to) {
    return std::max(0.0, std::chrono::duration<double>(to - from).count());
  };
  const double elapsed = seconds(clock.started, now);
  const double f = std::clamp(clock.fraction, 0.0, 1.0);
  double left = 0.0;
  if (f >= min_fraction) {
    const SteadyTime reported = clock.reported.value_or(now);
    const double at_report = seconds(clock.started, reported) * (1.0 - f) / f;
    left = std::max(0.0, at_report - seconds(reported, now));
  } else if (const auto mean = history.mean(clock.name)) {
    left = std::max(0.0, *mean - elapsed);
  } else {
    return std::nullopt;
  }
  return left + history.after(clock.index);
}

}  // namespace easel::server
