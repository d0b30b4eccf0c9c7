#include "event_hub.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "easel/server/job_store.hpp"

namespace easel::server {
namespace {

struct Collector final : EventSink {
  std::vector<FramePtr> frames;
  int went_away = 0;
  void deliver(FramePtr f) override { frames.push_back(std::move(f)); }
  void go_away() override { ++went_away; }
};

protocol::Event parse(const FramePtr& f) {
  return nlohmann::json::parse(*f->text).get<protocol::Event>();
}

TEST(EventHub, NumbersEventsAndFiltersByJob) {
  EventHub hub(100, 50);
  auto all = std::make_shared<Collector>();
  auto one = std::make_shared<Collector>();
  (void)hub.subscribe(all, "", std::nullopt);
  (void)hub.subscribe(one, "j1", std::nullopt);
  hub.publish("j1", protocol::LogEventData{"info", "a"});
  hub.publish("j2", protocol::LogEventData{"info", "b"});
  hub.publish("j1", protocol::ProgressEventData{"s", 0.5, 0.1, ""});
  ASSERT_EQ(all->frames.size(), 3U);
  ASSERT_EQ(one->frames.size(), 2U);
  EXPECT_EQ(parse(all->frames[0]).seq, 101U);  // continues after the restored sequence number
  EXPECT_EQ(parse(one->frames[1]).seq, 103U);
  EXPECT_EQ(parse(one->frames[1]).job, "j1");
  EXPECT_EQ(hub.last_seq(), 103U);
}

TEST(EventHub, ReplaysAfterSinceWithLatestSnapshotOnly) {
  EventHub hub(0, 50);
  hub.publish("j", protocol::LogEventData{"info", "1"});                              // seq 1
  hub.publish_snapshot("j", "paint", "PNG-A", 2, 2);                                  // seq 2
  hub.publish("j", protocol::StageEventData{"paint", 1, 2, "running", 0.0, {}, ""});  // seq 3
  hub.publish_snapshot("j", "paint", "PNG-B", 2, 2);                                  // seq 4
  hub.publish("other", protocol::LogEventData{"info", "x"});                          // seq 5
  auto c = std::make_shared<Collector>();
  const auto sub = hub.subscribe(c, "j", 1);
  ASSERT_EQ(sub.replay.size(), 2U);
  EXPECT_EQ(sub.replay[0]->seq, 3U);
  EXPECT_TRUE(sub.replay[1]->snapshot);
  EXPECT_EQ(*sub.replay[1]->binary, "PNG-B");
  const auto none = hub.subscribe(std::make_shared<Collector>(), "j", std::nullopt);
  EXPECT_TRUE(none.replay.empty());
}

TEST(EventHub, AsksForResyncWhenEventsWereDiscarded) {
  EventHub hub(0, 3);
  for (int i = 0; i < 6; ++i)
    hub.publish("j", protocol::LogEventData{"info", std::to_string(i)});
  const auto sub = hub.subscribe(std::make_shared<Collector>(), "j", 1);
  ASSERT_EQ(sub.replay.size(), 4U);
  const auto first = parse(sub.replay[0]);
  ASSERT_TRUE(std::holds_alternative<protocol::ResyncEventData>(first.data));
  EXPECT_EQ(std::get<protocol::ResyncEventData>(first.data).oldest_seq, 4U);
  EXPECT_EQ(sub.replay[1]->seq, 4U);
  // Nothing was lost after seq 3: no resync.
  EXPECT_EQ(hub.subscribe(std::make_shared<Collector>(), "j", 3).replay.size(), 3U);
}

TEST(EventHub, ReplayBufferIsBoundedInBytes) {
  // Room for about three 1 KB log events, far below the event-count bound.
  const std::string line(1000, 'x');
  auto probe = std::make_shared<Collector>();
  EventHub sizing(0, 100);
  (void)sizing.subscribe(probe, "", std::nullopt);
  sizing.publish("j", protocol::LogEventData{"info", line});
  const std::size_t one = EventHub::frame_bytes(*probe->frames.at(0));
  ASSERT_GT(one, line.size());

  EventHub hub(0, 100, {}, 3 * one + one / 2);
  for (int i = 0; i < 10; ++i)
    hub.publish("j", protocol::LogEventData{"info", line});
  const auto sub = hub.subscribe(std::make_shared<Collector>(), "j", 0);
  // A resync notice, then the three newest events.
  ASSERT_EQ(sub.replay.size(), 4U);
  ASSERT_TRUE(std::holds_alternative<protocol::ResyncEventData>(parse(sub.replay[0]).data));
  EXPECT_EQ(sub.replay[1]->seq, 8U);
  EXPECT_EQ(sub.replay[3]->seq, 10U);

  // One event larger than the whole budget is still kept (the newest always is).
  EventHub tiny(0, 100, {}, 10);
  tiny.publish("j", protocol::LogEventData{"info", line});
  tiny.publish("j", protocol::LogEventData{"info", line});
  const auto last = tiny.subscribe(std::make_shared<Collector>(), "j", 1);
  ASSERT_EQ(last.replay.size(), 1U);
  EXPECT_EQ(last.replay[0]->seq, 2U);
}

TEST(EventHub, ReservesSequenceNumbersBeforeHandingThemOut) {
  std::vector<std::uint64_t> reserved;
  std::uint64_t highest = 0;
  const auto check_and_record = [&](std::uint64_t up_to) { reserved.push_back(up_to); };
  {
    EventHub hub(0, 10, {check_and_record, 100});
    auto c = std::make_shared<Collector>();
    (void)hub.subscribe(c, "", std::nullopt);
    for (int i = 0; i < 250; ++i) {
      hub.publish("j", protocol::LogEventData{"info", std::to_string(i)});
      // Every number handed out is covered by a reservation made before it.
      ASSERT_FALSE(reserved.empty());
      EXPECT_LE(c->frames.back()->seq, reserved.back());
    }
    hub.publish_snapshot("j", "paint", "PNG", 1, 1);
    highest = c->frames.back()->seq;
    EXPECT_EQ(highest, 251U);
  }
  EXPECT_EQ(reserved, (std::vector<std::uint64_t>{100, 200, 300}));
  // A hub started from the last reservation (as after a crash) never repeats a number.
  EventHub restarted(reserved.back(), 10, {check_and_record, 100});
  auto c = std::make_shared<Collector>();
  (void)restarted.subscribe(c, "", std::nullopt);
  restarted.publish("j", protocol::LogEventData{"info", "after"});
  EXPECT_GT(c->frames.back()->seq, highest);
  EXPECT_EQ(reserved.back(), 400U);
}

TEST(EventHub, HandsOutNothingWhenTheReservationFails) {
  bool fail = true;
  EventHub hub(5, 10,
               {[&](std::uint64_t) {
                  if (fail) throw std::runtime_error("disk full");
                },
                10});
  EXPECT_THROW(hub.publish("j", protocol::LogEventData{"info", "x"}), std::runtime_error);
  EXPECT_EQ(hub.last_seq(), 5U);
  fail = false;
  EXPECT_EQ(hub.publish("j", protocol::LogEventData{"info", "y"})->seq, 6U);
}

TEST(EventHub, DropsExpiredSubscribersAndTellsLiveOnesToGoAway) {
  EventHub hub(0, 10);
  auto keep = std::make_shared<Collector>();
  (void)hub.subscribe(keep, "", std::nullopt);
  {
    auto gone = std::make_shared<Collector>();
    (void)hub.subscribe(gone, "", std::nullopt);
  }
  hub.publish("j", protocol::LogEventData{"info", "x"});
  hub.close_all();
  EXPECT_EQ(keep->frames.size(), 1U);
  EXPECT_EQ(keep->went_away, 1);
}

// Counts the blocks allocate_shared gets back: a control block is only freed once no weak_ptr
// refers to it, so a freed block proves the hub forgot the closed client.
template <typename T>
struct CountingAllocator {
  using value_type = T;
  int* freed;
  explicit CountingAllocator(int* f) : freed(f) {}
  template <typename U>
  CountingAllocator(const CountingAllocator<U>& o) : freed(o.freed) {}  // NOLINT: rebind
  T* allocate(std::size_t n) { return std::allocator<T>().allocate(n); }
  void deallocate(T* p, std::size_t n) {
    ++*freed;
    std::allocator<T>().deallocate(p, n);
  }
  template <typename U>
  bool operator==(const CountingAllocator<U>& o) const {
    return freed == o.freed;
  }
};

TEST(EventHub, ForgetsClosedClientsWithoutWaitingForAnEvent) {
  EventHub hub(0, 10);
  int freed = 0;
  (void)hub.subscribe(std::allocate_shared<Collector>(CountingAllocator<Collector>(&freed)), "",
                      std::nullopt);
  EXPECT_EQ(freed, 0) << "the hub's weak_ptr keeps the closed client's block";
  auto next = std::make_shared<Collector>();
  (void)hub.subscribe(next, "", std::nullopt);  // an idle server: no publish in between
  EXPECT_EQ(freed, 1);
}

// A log whose store is away for the first `failures` appends (a restart), then numbers from 1000.
class FlakyLog final : public EventLog {
 public:
  explicit FlakyLog(int failures) : failures_(failures) {}
  std::uint64_t append(const LoggedEvent& e) override {
    ++calls;
    if (failures_-- > 0) throw StoreError("job store: connection lost");
    appended.push_back(e);
    return 1000 + appended.size();
  }
  std::vector<LoggedEvent> read_after(std::uint64_t /*after*/, std::size_t /*limit*/) override {
    return {};
  }
  std::vector<LoggedEvent> read_newest(std::size_t /*limit*/) override { return {}; }
  bool wait(std::chrono::milliseconds /*timeout*/) override { return false; }
  void prune(std::chrono::seconds /*age*/) override {}
  int calls = 0;
  std::vector<LoggedEvent> appended;

 private:
  int failures_;
};

// With a fleet's log the hub numbers nothing itself: the log's number is the event's, the frame
// goes to clients only when the log's reader delivers it, and a store away for a moment (a
// restart) is waited for rather than failing the job; one away for good makes the publish throw.
TEST(EventHub, WithALogTheLogNumbersAndDeliversAndAShortOutageIsWaitedFor) {
  FlakyLog log(2);
  EventHub hub(0, 50, {}, std::numeric_limits<std::size_t>::max(), &log);
  auto all = std::make_shared<Collector>();
  (void)hub.subscribe(all, "", std::nullopt);
  const auto frame = hub.publish("j", protocol::LogEventData{"info", "a"});
  EXPECT_EQ(log.calls, 3);
  ASSERT_EQ(log.appended.size(), 1U);
  EXPECT_EQ(frame->seq, 1001U);
  EXPECT_EQ(parse(frame).seq, 1001U);
  EXPECT_TRUE(all->frames.empty()) << "delivered before the log's reader had it";
  LoggedEvent back = log.appended[0];
  back.seq = frame->seq;
  back.text = *frame->text;
  hub.deliver(back);
  ASSERT_EQ(all->frames.size(), 1U);
  EXPECT_EQ(parse(all->frames[0]).seq, 1001U);
  EXPECT_EQ(hub.last_seq(), 1001U);

  FlakyLog down(100);
  EventHub stranded(0, 50, {}, std::numeric_limits<std::size_t>::max(), &down);
  EXPECT_THROW(stranded.publish("j", protocol::LogEventData{"info", "b"}), StoreError);
  EXPECT_EQ(down.calls, 6);
}

}  // namespace
}  // namespace easel::server
