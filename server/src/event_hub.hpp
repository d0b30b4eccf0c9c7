#pragma once
// Fan-out of job events to WebSocket clients. Every event is serialised once into an immutable
// frame that all clients share; each client keeps its own bounded queue (websocket_session.cpp).
// The hub also keeps the most recent events so a client can resume from a sequence number.

#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "easel/protocol/event.hpp"
#include "event_log.hpp"

namespace easel::server {

struct OutFrame {
  std::uint64_t seq = 0;
  std::string job;
  bool snapshot = false;
  bool arm = false;  ///< latest-wins per job, like snapshots (but no binary frame)
  std::shared_ptr<const std::string> text;    ///< the JSON event
  std::shared_ptr<const std::string> binary;  ///< the PNG, for snapshots
};
using FramePtr = std::shared_ptr<const OutFrame>;

/// A client of the hub. Both calls come from any thread and must only post onto the client's
/// strand.
class EventSink {
 public:
  virtual ~EventSink() = default;
  virtual void deliver(FramePtr frame) = 0;
  /// The server is shutting down: close with 1001 once pending frames are written.
  virtual void go_away() = 0;
};

/// Makes sequence numbers durable without a write per event (hi/lo allocation): before the hub
/// hands out a number above the last reservation it calls `persist(seq + block - 1)`, and a
/// restarted hub starts above the persisted value. A crash then skips at most `block` numbers and
/// never repeats one. `persist` runs under the hub's lock and may throw (the publish then throws
/// and hands out nothing).
struct SeqReservation {
  std::function<void(std::uint64_t reserved_up_to)> persist;  ///< empty: nothing is persisted
  std::uint64_t block = 1024;
};

class EventHub {
 public:
  /// `last_seq`: the highest number that may have been handed out before (the persisted
  /// reservation after a restart); the first event gets last_seq + 1. The replay buffer keeps at
  /// most `replay_capacity` events and about `replay_bytes` bytes of them (frame_bytes()).
  ///
  /// With a `log` (a fleet's store) the log numbers the events and `reservation` is unused: a
  /// publish appends to the log and returns the frame it will be, and the frames reach this
  /// hub's clients when the log's reader hands them to deliver(), every node's in one order.
  EventHub(std::uint64_t last_seq, std::size_t replay_capacity, SeqReservation reservation = {},
           std::size_t replay_bytes = std::numeric_limits<std::size_t>::max(),
           EventLog* log = nullptr);

  /// What a retained frame costs, as counted against `replay_bytes`: its text and job id plus a
  /// fixed estimate of the frame's and its allocations' bookkeeping.
  [[nodiscard]] static std::size_t frame_bytes(const OutFrame& frame);

  /// Assigns the next sequence number, serialises, remembers (except snapshots) and delivers.
  FramePtr publish(const std::string& job, protocol::EventData data);
  FramePtr publish_snapshot(const std::string& job, const std::string& stage, std::string png,
                            int width, int height);
  /// An arm state: numbered and delivered like any event, but not kept in the replay buffer (only
  /// the job's latest one is replayed), and latest-wins in each client's queue.
  FramePtr publish_arm(const std::string& job, protocol::ArmEventData data);
  /// Forgets the job's latest snapshot and arm state (called when it finishes).
  void forget_latest(const std::string& job);
  /// A frame the log recorded (any node's), in the log's order: remembered and delivered like a
  /// frame this hub numbered. A job's terminal state forgets its latest snapshot and arm state.
  void deliver(const LoggedEvent& event);

  struct Subscription {
    std::vector<FramePtr> replay;  ///< events after `since`, in order, to send before live ones
  };
  /// `job` empty = every job. `since`: replay retained events with seq > since (and the latest
  /// snapshot and arm state of each job); when events after `since` were already discarded, the
  /// replay starts with a resync event.
  Subscription subscribe(const std::shared_ptr<EventSink>& sink, const std::string& job,
                         std::optional<std::uint64_t> since);

  [[nodiscard]] std::uint64_t last_seq() const;
  /// Asks every client to go away (shutdown).
  void close_all();

 private:
  FramePtr make_frame(const std::string& job, const protocol::EventData& data, std::uint64_t seq);
  /// Numbers the frame in the log (outside mutex_: the log orders the fleet's appends).
  FramePtr append_to_log(const std::string& job, const protocol::EventData& data, FrameKind kind,
                         std::string png);
  void remember(const FramePtr& frame);  // under mutex_: into the replay buffer or the latest
  std::uint64_t next_seq();              // under mutex_
  void fan_out(const FramePtr& frame);   // under mutex_

  struct Subscriber {
    std::weak_ptr<EventSink> sink;
    std::string job;
  };
  EventLog* log_;
  mutable std::mutex mutex_;
  std::uint64_t seq_;
  SeqReservation reservation_;
  std::uint64_t reserved_up_to_;  // numbers up to this one are covered by a persisted reservation
  std::size_t capacity_;
  std::size_t capacity_bytes_;
  std::size_t recent_bytes_ = 0;
  std::deque<FramePtr> recent_;
  std::uint64_t discarded_up_to_ = 0;  // highest seq dropped from recent_
  std::map<std::string, FramePtr> snapshots_;
  std::map<std::string, FramePtr> arm_states_;
  std::vector<Subscriber> subscribers_;
};

}  // namespace easel::server
