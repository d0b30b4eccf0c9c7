// The fleet's event log in a real PostgreSQL (testing::PostgresServer): numbers handed out by
// several nodes at once are read back by a reader that never misses one and never sees them out
// of order; a notification wakes the reader; snapshots are latest-wins and old events go.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "easel/server/job_store.hpp"
#include "easel/testing/postgres_server.hpp"
#include "event_log.hpp"

namespace easel::server {
namespace {

using namespace std::chrono_literals;

struct Fleet {
  std::string uri;
  std::unique_ptr<JobStore> store;  // migrates the schema, as a starting server does
  explicit Fleet(std::string u)
      : uri(std::move(u)), store(open_job_store(parse_store_uri(uri, "unused"))) {}
  std::unique_ptr<EventLog> node(const std::string& name) const {
    return open_event_log(parse_store_uri(uri, "unused"), name);
  }
};

LoggedEvent event(const std::string& job, int n, FrameKind kind = FrameKind::event) {
  return {0, job, kind, nlohmann::json{{"seq", 0}, {"job", job}, {"n", n}}.dump(),
          kind == FrameKind::snapshot ? std::string("\x89PNG\0\x01", 6) : std::string()};
}

TEST(PostgresEventLog, ASqliteStoreHasNone) {
  EXPECT_EQ(open_event_log(parse_store_uri("", "/tmp"), "solo"), nullptr);
}

// Four writers on two nodes append at once while a reader reads "after the last one I saw":
// the reader ends with every event exactly once, in increasing numbers, each writer's in the
// order it wrote them, and each event's text carries its number.
TEST(PostgresEventLog, ReadersSeeEveryNodesEventsOnceInOneOrder) {
  EASEL_REQUIRE_POSTGRES(pg);
  const Fleet fleet(pg->create_database());
  const auto a = fleet.node("a");
  const auto b = fleet.node("b");
  const auto reader = fleet.node("c");
  constexpr int kWriters = 4;
  constexpr int kEach = 150;
  std::atomic<int> writing{kWriters};
  std::vector<std::thread> writers;
  for (int w = 0; w < kWriters; ++w) {
    writers.emplace_back([&, w] {
      EventLog& log = w % 2 == 0 ? *a : *b;
      for (int i = 0; i < kEach; ++i)
        (void)log.append(event("job-" + std::to_string(w), i));
      --writing;
    });
  }
  std::vector<LoggedEvent> seen;
  std::uint64_t after = 0;
  for (;;) {
    const bool done = writing == 0;
    for (auto& e : reader->read_after(after, 64)) {
      after = e.seq;
      seen.push_back(std::move(e));
    }
    if (done && reader->read_after(after, 1).empty()) break;
  }
  for (auto& t : writers)
    t.join();
  ASSERT_EQ(seen.size(), static_cast<std::size_t>(kWriters * kEach));
  std::map<std::string, int> next;
  for (std::size_t i = 0; i < seen.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(seen[i].seq, seen[i - 1].seq);
    }
    const auto doc = nlohmann::json::parse(seen[i].text);
    EXPECT_EQ(doc.at("seq"), seen[i].seq);
    EXPECT_EQ(doc.at("n"), next[seen[i].job]++) << seen[i].job;
  }
}

TEST(PostgresEventLog, AnAppendWakesAWaitingReader) {
  EASEL_REQUIRE_POSTGRES(pg);
  const Fleet fleet(pg->create_database());
  const auto writer = fleet.node("a");
  const auto reader = fleet.node("b");
  EXPECT_FALSE(reader->wait(50ms)) << "nothing was appended";
  std::thread later([&] {
    std::this_thread::sleep_for(100ms);
    (void)writer->append(event("j", 1));
  });
  const auto asked = std::chrono::steady_clock::now();
  bool woken = false;
  while (!woken && std::chrono::steady_clock::now() - asked < 10s)
    woken = reader->wait(10s);
  later.join();
  EXPECT_TRUE(woken);
  EXPECT_LT(std::chrono::steady_clock::now() - asked, 5s);
  EXPECT_EQ(reader->read_after(0, 10).size(), 1U);
}

// A snapshot replaces the job's one before it as it is appended (not at the next prune: ten a
// second, each with its picture, would otherwise pile up between prunes).
TEST(PostgresEventLog, KeepsTheLatestSnapshotOfEachJobWithItsBytesAndForgetsOldEvents) {
  EASEL_REQUIRE_POSTGRES(pg);
  const Fleet fleet(pg->create_database());
  const auto log = fleet.node("a");
  (void)log->append(event("j", 1));
  (void)log->append(event("j", 2, FrameKind::snapshot));
  const auto last = log->append(event("j", 3, FrameKind::snapshot));
  (void)log->append(event("k", 4, FrameKind::snapshot));
  (void)log->append(event("j", 5, FrameKind::arm));
  auto kept = log->read_after(0, 100);
  ASSERT_EQ(kept.size(), 4U);
  EXPECT_EQ(kept[1].seq, last);
  EXPECT_EQ(kept[1].kind, FrameKind::snapshot);
  EXPECT_EQ(kept[1].png, std::string("\x89PNG\0\x01", 6));
  EXPECT_EQ(kept[3].kind, FrameKind::arm);
  EXPECT_EQ(log->read_newest(2).front().seq, kept[2].seq) << "the newest, oldest first";
  std::this_thread::sleep_for(1100ms);
  log->prune(1s);
  EXPECT_TRUE(log->read_after(0, 100).empty());
}

}  // namespace
}  // namespace easel::server
