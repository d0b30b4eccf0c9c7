#pragma once
// The fleet's record of job events (docs/fleet.md): when servers share a PostgreSQL store, every
// node's events are numbered in one order by the store and read back by every node, so a
// WebSocket client on any node sees the events of every job, in order, and `since=` means the
// same on every node. A lone server (SQLite) has no log: its hub numbers its own events.

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace easel::server {

struct StoreLocation;

/// How a frame is replayed: every event is kept; snapshots and arm states are latest-wins per
/// job (and the log keeps only the latest of each).
enum class FrameKind { event, snapshot, arm };

struct LoggedEvent {
  std::uint64_t seq = 0;
  std::string job;
  FrameKind kind = FrameKind::event;
  std::string text;  ///< the event's JSON; its "seq" is the one above
  std::string png;   ///< a snapshot's picture
};

class EventLog {
 public:
  virtual ~EventLog() = default;
  /// Records the event (its `seq` ignored, its text's "seq" replaced) and returns the number it
  /// was given: above every number any node was given before, and committed in that order, so a
  /// reader that has read up to n never finds a later number below n. Throws StoreError.
  virtual std::uint64_t append(const LoggedEvent& event) = 0;
  /// The recorded events numbered above `after`, oldest first, at most `limit`; their text
  /// carries their number.
  virtual std::vector<LoggedEvent> read_after(std::uint64_t after, std::size_t limit) = 0;
  /// The newest `limit` events, oldest first (what a starting node replays from).
  virtual std::vector<LoggedEvent> read_newest(std::size_t limit) = 0;
  /// Blocks until an event may have been appended (by any node: true) or `timeout` passed.
  virtual bool wait(std::chrono::milliseconds timeout) = 0;
  /// Forgets events older than `age`, and snapshots and arm states a later one replaced.
  virtual void prune(std::chrono::seconds age) = 0;
};

/// The store's event log: nullptr for a SQLite store (one server), a PostgreSQL log otherwise.
/// `node` is recorded with each event (who said it).
std::unique_ptr<EventLog> open_event_log(const StoreLocation& store, const std::string& node);

}  // namespace easel::server
