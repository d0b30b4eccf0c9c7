#pragma once
// Counters and histograms for GET /metrics (Prometheus text exposition format 0.0.4).

#include <array>
#include <atomic>
#include <map>
#include <mutex>
#include <string>

namespace easel::server {

class Metrics {
 public:
  void count_response(int status);
  void observe_stage(const std::string& stage, double seconds);

  std::atomic<long> websocket_clients{0};
  std::atomic<long> http_connections{0};
  std::atomic<long> dropped_snapshots{0};       ///< replaced by a newer one before it was sent
  std::atomic<long> dropped_arm_states{0};      ///< likewise, arm states (per job)
  std::atomic<long> slow_clients_closed{0};     ///< event queue overflowed or a write timed out
  std::atomic<long> websocket_queued_bytes{0};  ///< event frames waiting in all clients' queues
  std::atomic<long> rejected_connections{0};    ///< over the connection limit
  std::atomic<long> blocking_requests{0};       ///< long requests waiting or running in the pool

  /// `jobs_by_state`: state name → count.
  [[nodiscard]] std::string render(const std::map<std::string, long>& jobs_by_state) const;

 private:
  static constexpr std::array<double, 10> kBuckets{0.01, 0.05, 0.1, 0.5, 1, 2, 5, 10, 30, 120};
  struct Histogram {
    std::array<long, kBuckets.size()> counts{};
    long count = 0;
    double sum = 0.0;
  };
  mutable std::mutex mutex_;
  std::map<int, long> responses_;  // by status code
  std::map<std::string, Histogram> stages_;
};

}  // namespace easel::server
