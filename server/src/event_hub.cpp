#include "event_hub.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

#include "clock.hpp"
#include "easel/server/job_store.hpp"

namespace easel::server {

EventHub::EventHub(std::uint64_t last_seq, std::size_t replay_capacity, SeqReservation reservation,
                   std::size_t replay_bytes, EventLog* log)
    : log_(log),
      seq_(last_seq),
      reservation_(std::move(reservation)),
      reserved_up_to_(last_seq),
      capacity_(replay_capacity == 0 ? 1 : replay_capacity),
      capacity_bytes_(replay_bytes) {
  if (reservation_.block == 0) reservation_.block = 1;
  // Events retained before a restart are gone; a client resuming from an older seq must resync.
  discarded_up_to_ = last_seq;
}

std::uint64_t EventHub::next_seq() {
  if (reservation_.persist && seq_ >= reserved_up_to_) {
    const std::uint64_t up_to = seq_ + reservation_.block;
    reservation_.persist(up_to);  // first: a number is only handed out once it is durable
    reserved_up_to_ = up_to;
  }
  return ++seq_;
}

std::size_t EventHub::frame_bytes(const OutFrame& frame) {
  // Beyond the characters: OutFrame and the text's std::string, each in a make_shared block with
  // its control block, the malloc headers of those and of the two heap buffers, and the deque
  // slot (an estimate from the sizes of those parts on 64-bit glibc).
  constexpr std::size_t kOverhead = 224;
  return kOverhead + frame.job.capacity() + (frame.text ? frame.text->capacity() : 0);
}

FramePtr EventHub::make_frame(const std::string& job, const protocol::EventData& data,
                              std::uint64_t seq) {
  const protocol::Event event{seq, job, rfc3339_now(true), data};
  auto frame = std::make_shared<OutFrame>();
  frame->seq = seq;
  frame->job = job;
  frame->text = std::make_shared<const std::string>(nlohmann::json(event).dump());
  return frame;
}

void EventHub::fan_out(const FramePtr& frame) {
  std::size_t live = 0;
  for (auto& s : subscribers_) {
    auto sink = s.sink.lock();
    if (!sink) continue;
    subscribers_[live++] = s;
    if (s.job.empty() || s.job == frame->job) sink->deliver(frame);
  }
  subscribers_.resize(live);
}

void EventHub::remember(const FramePtr& frame) {
  if (frame->snapshot) {
    snapshots_[frame->job] = frame;
    return;
  }
  if (frame->arm) {
    arm_states_[frame->job] = frame;
    return;
  }
  recent_.push_back(frame);
  recent_bytes_ += frame_bytes(*frame);
  // The newest event always stays, however large: a client resuming right after it gets it.
  while (recent_.size() > capacity_ || (recent_bytes_ > capacity_bytes_ && recent_.size() > 1)) {
    discarded_up_to_ = recent_.front()->seq;
    recent_bytes_ -= frame_bytes(*recent_.front());
    recent_.pop_front();
  }
}

namespace {
FramePtr with_kind(const FramePtr& base, FrameKind kind, std::string png) {
  if (kind == FrameKind::event) return base;
  auto frame = std::make_shared<OutFrame>(*base);
  frame->snapshot = kind == FrameKind::snapshot;
  frame->arm = kind == FrameKind::arm;
  if (frame->snapshot) frame->binary = std::make_shared<const std::string>(std::move(png));
  return frame;
}
}  // namespace

FramePtr EventHub::append_to_log(const std::string& job, const protocol::EventData& data,
                                 FrameKind kind, std::string png) {
  const FramePtr unnumbered = make_frame(job, data, 0);
  LoggedEvent logged{0, job, kind, *unnumbered->text, std::move(png)};
  // A store that restarts (a failover, an upgrade) is back within seconds, and its connection is
  // made again by the next statement: a job must not fail for that. About 3 s in all, then the
  // publish throws as a lone hub's does when its reservation cannot be written.
  std::uint64_t seq = 0;
  for (auto backoff = std::chrono::milliseconds(100);; backoff *= 2) {
    try {
      seq = log_->append(logged);
      break;
    } catch (const StoreError&) {
      if (backoff > std::chrono::milliseconds(1600)) throw;
      std::this_thread::sleep_for(backoff);
    }
  }
  return with_kind(make_frame(job, data, seq), kind, std::move(logged.png));
}

FramePtr EventHub::publish(const std::string& job, protocol::EventData data) {
  if (log_ != nullptr) return append_to_log(job, data, FrameKind::event, {});
  const std::lock_guard lock(mutex_);
  auto frame = make_frame(job, data, next_seq());
  remember(frame);
  fan_out(frame);
  return frame;
}

FramePtr EventHub::publish_snapshot(const std::string& job, const std::string& stage,
                                    std::string png, int width, int height) {
  const auto bytes = static_cast<std::uint64_t>(png.size());
  const protocol::SnapshotEventData data{stage, bytes, width, height};
  if (log_ != nullptr) return append_to_log(job, data, FrameKind::snapshot, std::move(png));
  const std::lock_guard lock(mutex_);
  auto frame = with_kind(make_frame(job, data, next_seq()), FrameKind::snapshot, std::move(png));
  remember(frame);
  fan_out(frame);
  return frame;
}

FramePtr EventHub::publish_arm(const std::string& job, protocol::ArmEventData data) {
  if (log_ != nullptr) return append_to_log(job, data, FrameKind::arm, {});
  const std::lock_guard lock(mutex_);
  auto frame = with_kind(make_frame(job, data, next_seq()), FrameKind::arm, {});
  remember(frame);
  fan_out(frame);
  return frame;
}

void EventHub::deliver(const LoggedEvent& event) {
  auto base = std::make_shared<OutFrame>();
  base->seq = event.seq;
  base->job = event.job;
  base->text = std::make_shared<const std::string>(event.text);
  const FramePtr frame = with_kind(base, event.kind, event.png);
  // Another node's job that ended: its latest snapshot and arm state are not replayed any more
  // (the node that ran it forgot them itself; this one learns of the end only here).
  bool ended = false;
  if (event.kind == FrameKind::event && event.text.find(R"("type":"job")") != std::string::npos) {
    try {
      const auto j = nlohmann::json::parse(event.text);
      ended = protocol::is_terminal(protocol::job_state_from_string(j.value("state", "")));
    } catch (const std::exception&) {  // NOLINT(bugprone-empty-catch): a newer node's state
    }
  }
  const std::lock_guard lock(mutex_);
  seq_ = std::max(seq_, event.seq);
  remember(frame);
  fan_out(frame);
  if (ended) {
    snapshots_.erase(event.job);
    arm_states_.erase(event.job);
  }
}

void EventHub::forget_latest(const std::string& job) {
  const std::lock_guard lock(mutex_);
  snapshots_.erase(job);
  arm_states_.erase(job);
}

EventHub::Subscription EventHub::subscribe(const std::shared_ptr<EventSink>& sink,
                                           const std::string& job,
                                           std::optional<std::uint64_t> since) {
  const std::lock_guard lock(mutex_);
  Subscription sub;
  if (since) {
    if (*since < discarded_up_to_) {
      const std::uint64_t oldest = recent_.empty() ? seq_ + 1 : recent_.front()->seq;
      sub.replay.push_back(make_frame(
          job,
          protocol::ResyncEventData{oldest, "events up to seq " + std::to_string(discarded_up_to_) +
                                                " are no longer retained; read the job state "
                                                "over HTTP"},
          0));
    }
    // Snapshots and arm states are latest-wins: only the newest of each per job is replayed, in
    // seq order.
    std::vector<FramePtr> snaps;
    for (const auto* latest : {&snapshots_, &arm_states_}) {
      for (const auto& [id, f] : *latest) {
        if (f->seq > *since && (job.empty() || id == job)) snaps.push_back(f);
      }
    }
    std::sort(snaps.begin(), snaps.end(),
              [](const FramePtr& a, const FramePtr& b) { return a->seq < b->seq; });
    auto s = snaps.begin();
    for (const auto& f : recent_) {
      if (f->seq <= *since || !(job.empty() || f->job == job)) continue;
      while (s != snaps.end() && (*s)->seq < f->seq)
        sub.replay.push_back(*s++);
      sub.replay.push_back(f);
    }
    while (s != snaps.end())
      sub.replay.push_back(*s++);
  }
  // Closed clients are otherwise only dropped by the next publish: on an idle server every
  // connect/disconnect would leave an entry, and its weak_ptr keeps the session's make_shared
  // block allocated.
  std::erase_if(subscribers_, [](const Subscriber& s) { return s.sink.expired(); });
  subscribers_.push_back({sink, job});
  return sub;
}

std::uint64_t EventHub::last_seq() const {
  const std::lock_guard lock(mutex_);
  return seq_;
}

void EventHub::close_all() {
  std::vector<std::shared_ptr<EventSink>> sinks;
  {
    const std::lock_guard lock(mutex_);
    for (auto& s : subscribers_) {
      if (auto p = s.sink.lock()) sinks.push_back(std::move(p));
    }
  }
  for (auto& s : sinks)
    s->go_away();
}

}  // namespace easel::server
