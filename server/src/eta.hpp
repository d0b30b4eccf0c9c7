#pragma once
// How long a running job still takes: what is left of the current stage at the rate it had gone
// when it last reported (its elapsed time over the share it reported done), counted down since,
// plus the stages after it at their mean duration on this server. Counted down, not
// re-extrapolated: between two reports (a trip to the pots, the pause between rounds) the share
// done stands still, and elapsed × (1 − f) / f would grow the ETA while the time passes. Stages are
// not equal: on the sample with the simulated arm the paint stage is 95 % of the job, so counting
// each stage as a tenth of the job (what progress does) gave ETAs off by 20×.

#include <chrono>
#include <map>
#include <mutex>
#include <optional>
#include <string>

namespace easel::server {

using SteadyTime = std::chrono::steady_clock::time_point;

/// Where one job is: its current stage, since when, and the share of it done (0..1).
struct StageClock {
  int index = -1;
  std::string name;
  SteadyTime started{};
  double fraction = 0.0;
  /// When `fraction` was reported; unset = now.
  std::optional<SteadyTime> reported;
};

/// Stage durations seen on this server (all jobs), and the stage order they came in. Thread-safe.
class StageDurations {
 public:
  void record(int index, const std::string& name, double seconds);
  /// Mean seconds of `name`, when it has finished at least once.
  [[nodiscard]] std::optional<double> mean(const std::string& name) const;
  /// The summed means of the stages seen after `index` (a stage never seen counts 0).
  [[nodiscard]] double after(int index) const;

 private:
  struct Sum {
    double seconds = 0.0;
    int count = 0;
  };
  mutable std::mutex mutex_;
  std::map<int, std::string> order_;
  std::map<std::string, Sum> sums_;
};

/// Seconds left, or nothing while the current stage has neither reported progress (at least
/// `min_fraction`) nor run before.
[[nodiscard]] std::optional<double> estimate_eta(const StageClock& clock,
                                                 const StageDurations& history, SteadyTime now,
                                                 double min_fraction = 0.02);

}  // namespace easel::server
