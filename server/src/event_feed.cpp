#include "event_feed.hpp"

#include <cstdio>
#include <string>

namespace easel::server {

HubStart hub_start(EventLog* log, std::uint64_t store_last_seq, std::size_t replay_events) {
  HubStart start{store_last_seq, {}};
  if (log == nullptr) return start;
  start.replay = log->read_newest(replay_events);
  if (!start.replay.empty()) start.last_seq = start.replay.front().seq - 1;
  return start;
}

EventFeed::EventFeed(EventLog& log, EventHub& hub, std::uint64_t after, EventFeedOptions options)
    : log_(log), hub_(hub), after_(after), options_(options), thread_([this] { run(); }) {}

EventFeed::~EventFeed() {
  stop();
}

void EventFeed::stop() {
  if (stopping_.exchange(true)) return;
  thread_.join();
  try {
    while (deliver_new()) {
    }
  } catch (const std::exception&) {  // NOLINT(bugprone-empty-catch): said by run() already
  }
}

bool EventFeed::deliver_new() {
  const auto events = log_.read_after(after_, options_.batch);
  for (const auto& e : events) {
    hub_.deliver(e);
    after_ = e.seq;
  }
  return events.size() == options_.batch;
}

void EventFeed::run() {
  using Clock = std::chrono::steady_clock;
  std::string last_error;
  auto next_prune = Clock::now();
  auto next_look = Clock::now();
  bool more = true;
  while (!stopping_) {
    try {
      // Short waits, so that stop() is not kept waiting for a quiet log.
      if (!more && !log_.wait(std::min(options_.poll, std::chrono::milliseconds(250))) &&
          Clock::now() < next_look) {
        continue;
      }
      more = deliver_new();
      next_look = Clock::now() + options_.poll;
      if (std::chrono::steady_clock::now() >= next_prune) {
        log_.prune(options_.retention);
        next_prune = std::chrono::steady_clock::now() + options_.prune_every;
      }
      last_error.clear();
    } catch (const std::exception& e) {
      // The store is unreachable: said once; the next look finds every event still in order.
      if (e.what() != last_error) std::fprintf(stderr, "easel: cannot read events: %s\n", e.what());
      last_error = e.what();
      more = false;
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
  }
}

}  // namespace easel::server
