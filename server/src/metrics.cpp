#include "metrics.hpp"

#include <sstream>

namespace easel::server {

void Metrics::count_response(int status) {
  const std::lock_guard lock(mutex_);
  ++responses_[status];
}

void Metrics::observe_stage(const std::string& stage, double seconds) {
  const std::lock_guard lock(mutex_);
  auto& h = stages_[stage];
  for (std::size_t i = 0; i < kBuckets.size(); ++i) {
    if (seconds <= kBuckets[i]) ++h.counts[i];
  }
  ++h.count;
  h.sum += seconds;
}

std::string Metrics::render(const std::map<std::string, long>& jobs_by_state) const {
  std::ostringstream o;
  o << "# HELP easel_jobs Jobs known to the server, by state.\n# TYPE easel_jobs gauge\n";
  for (const auto& [state, n] : jobs_by_state)
    o << "easel_jobs{state=\"" << state << "\"} " << n << "\n";
  o << "# HELP easel_websocket_clients Connected WebSocket event clients.\n"
       "# TYPE easel_websocket_clients gauge\neasel_websocket_clients "
    << websocket_clients.load() << "\n";
  o << "# HELP easel_http_connections Open HTTP connections.\n"
       "# TYPE easel_http_connections gauge\neasel_http_connections "
    << http_connections.load() << "\n";
  o << "# HELP easel_blocking_requests Long requests (uploads, calibrations, captures) waiting or "
       "running off the I/O threads.\n# TYPE easel_blocking_requests gauge\n"
       "easel_blocking_requests "
    << blocking_requests.load() << "\n";
  o << "# HELP easel_websocket_dropped_snapshots_total Snapshots replaced by a newer one before "
       "a slow client got them.\n# TYPE easel_websocket_dropped_snapshots_total counter\n"
       "easel_websocket_dropped_snapshots_total "
    << dropped_snapshots.load() << "\n";
  o << "# HELP easel_websocket_dropped_arm_states_total Arm states replaced by a newer one of the "
       "same job before a slow client got them.\n# TYPE easel_websocket_dropped_arm_states_total "
       "counter\neasel_websocket_dropped_arm_states_total "
    << dropped_arm_states.load() << "\n";
  o << "# HELP easel_websocket_slow_clients_closed_total Clients closed because they fell too far "
       "behind.\n# TYPE easel_websocket_slow_clients_closed_total counter\n"
       "easel_websocket_slow_clients_closed_total "
    << slow_clients_closed.load() << "\n";
  o << "# HELP easel_websocket_queued_bytes Event frames waiting in WebSocket clients' queues "
       "(each queue is bounded).\n# TYPE easel_websocket_queued_bytes gauge\n"
       "easel_websocket_queued_bytes "
    << websocket_queued_bytes.load() << "\n";
  o << "# HELP easel_rejected_connections_total Connections closed at the connection limit.\n"
       "# TYPE easel_rejected_connections_total counter\neasel_rejected_connections_total "
    << rejected_connections.load() << "\n";
  const std::lock_guard lock(mutex_);
  o << "# HELP easel_http_responses_total HTTP responses, by status code.\n"
       "# TYPE easel_http_responses_total counter\n";
  for (const auto& [code, n] : responses_) {
    o << "easel_http_responses_total{code=\"" << code << "\"} " << n << "\n";
  }
  o << "# HELP easel_stage_duration_seconds Wall time of finished stages.\n"
       "# TYPE easel_stage_duration_seconds histogram\n";
  for (const auto& [stage, h] : stages_) {
    for (std::size_t i = 0; i < kBuckets.size(); ++i) {
      o << "easel_stage_duration_seconds_bucket{stage=\"" << stage << "\",le=\"" << kBuckets[i]
        << "\"} " << h.counts[i] << "\n";
    }
    o << "easel_stage_duration_seconds_bucket{stage=\"" << stage << "\",le=\"+Inf\"} " << h.count
      << "\n";
    o << "easel_stage_duration_seconds_sum{stage=\"" << stage << "\"} " << h.sum << "\n";
    o << "easel_stage_duration_seconds_count{stage=\"" << stage << "\"} " << h.count << "\n";
  }
  return o.str();
}

}  // namespace easel::server
