#include "event_hub.hpp"

#include <algorithm>

#include "clock.hpp"

namespace easel::server {

EventHub::EventHub(std::uint64_t last_seq, std::size_t replay_capacity, SeqReservation reservation,
                   std::size_t replay_bytes)
    : seq_(last_seq),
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

FramePtr EventHub::publish(const std::string& job, protocol::EventData data) {
  const std::lock_guard lock(mutex_);
  auto frame = make_frame(job, data, next_seq());
  recent_.push_back(frame);
  recent_bytes_ += frame_bytes(*frame);
  // The newest event always stays, however large: a client resuming right after it gets it.
  while (recent_.size() > capacity_ || (recent_bytes_ > capacity_bytes_ && recent_.size() > 1)) {
    discarded_up_to_ = recent_.front()->seq;
    recent_bytes_ -= frame_bytes(*recent_.front());
    recent_.pop_front();
  }
  fan_out(frame);
  return frame;
}

FramePtr EventHub::publish_snapshot(const std::string& job, const std::string& stage,
                                    std::string png, int width, int height) {
  const std::lock_guard lock(mutex_);
  const auto bytes = static_cast<std::uint64_t>(png.size());
  auto base = make_frame(job, protocol::SnapshotEventData{stage, bytes, width, height}, next_seq());
  auto frame = std::make_shared<OutFrame>(*base);
  frame->snapshot = true;
  frame->binary = std::make_shared<const std::string>(std::move(png));
  snapshots_[job] = frame;
  fan_out(frame);
  return frame;
}

FramePtr EventHub::publish_arm(const std::string& job, protocol::ArmEventData data) {
  const std::lock_guard lock(mutex_);
  auto base = make_frame(job, data, next_seq());
  auto frame = std::make_shared<OutFrame>(*base);
  frame->arm = true;
  arm_states_[job] = frame;
  fan_out(frame);
  return frame;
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
