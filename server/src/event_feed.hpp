#pragma once
// Hands a fleet's logged events (event_log.hpp) to this node's hub in the log's order, on a
// thread of its own: woken by the log's notifications, and every `poll` without one (a
// notification is lost with its connection; the table is the record).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

#include "event_hub.hpp"
#include "event_log.hpp"

namespace easel::server {

/// Where a hub starts: the number below its first replayable event, and those events (the log's
/// newest, oldest first) for a node that joins a fleet, so `since=` works on it at once.
struct HubStart {
  std::uint64_t last_seq = 0;
  std::vector<LoggedEvent> replay;
};

/// With a log, its newest `replay_events`; without, above `store_last_seq` (the store's
/// reservation and jobs' last numbers) with nothing to replay.
HubStart hub_start(EventLog* log, std::uint64_t store_last_seq, std::size_t replay_events);

struct EventFeedOptions {
  std::chrono::milliseconds poll{2000};  ///< a look at the log without a notification
  std::chrono::seconds retention{3600};  ///< how long the log keeps an event
  std::chrono::seconds prune_every{60};
  std::size_t batch = 512;  ///< events read per round trip
};

class EventFeed {
 public:
  /// Delivers the events numbered above `after`; starts at once, stops when destroyed.
  EventFeed(EventLog& log, EventHub& hub, std::uint64_t after, EventFeedOptions options = {});
  ~EventFeed();
  EventFeed(const EventFeed&) = delete;
  EventFeed& operator=(const EventFeed&) = delete;

  /// Delivers what the log holds now, then stops (the server's last events reach its clients).
  void stop();

 private:
  void run();
  bool deliver_new();  // true when it read a full batch (more may be waiting)

  EventLog& log_;
  EventHub& hub_;
  std::uint64_t after_;
  EventFeedOptions options_;
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace easel::server
