// The job store's contract, run against both backends: SQLite in a scratch folder and
// PostgreSQL in a fresh database of a real server (testing::PostgresServer; skipped, saying why,
// when PostgreSQL is not installed). Backend-specific behaviour is at the end.

#include "easel/server/job_store.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <thread>

#include "easel/testing/postgres_server.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::server {
namespace {

using protocol::JobState;

StoredJob make(const std::string& id, const std::string& key = "") {
  StoredJob j;
  j.job.id = id;
  j.job.created = j.job.updated = "2026-01-01T00:00:00Z";
  j.idempotency_key = key;
  j.fingerprint = "fp-" + id;
  j.inputs = {{"left", "left.png"}, {"params", nlohmann::json::object()}};
  return j;
}

StoredJob make_in(const std::string& id, JobState state) {
  auto j = make(id);
  j.job.state = state;
  return j;
}

enum class Backend { sqlite, postgresql };

// Names the backend in test output and in the CTest names ("# GetParam() = postgresql").
void PrintTo(Backend b, std::ostream* os) {
  *os << (b == Backend::sqlite ? "sqlite" : "postgresql");
}

class JobStoreTest : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    if (GetParam() == Backend::sqlite) {
      uri_ = "sqlite:" + (dir_ / "easel.db").string();
      return;
    }
    EASEL_REQUIRE_POSTGRES(pg);
    uri_ = pg->create_database();
  }
  [[nodiscard]] std::unique_ptr<JobStore> open() const {
    return open_job_store(parse_store_uri(uri_, dir_.path()));
  }

  testing::ScratchDir dir_;
  std::string uri_;
};

TEST_P(JobStoreTest, PersistsAcrossReopenInSubmissionOrder) {
  {
    const auto store = open();
    store->insert(make("b"));
    store->insert(make("a", "key-1"));
    auto job = make("b").job;
    job.state = JobState::running;
    job.stage = "ingest";
    job.last_seq = 77;
    store->update(job);
  }
  const auto store = open();
  const auto all = store->all();
  ASSERT_EQ(all.size(), 2U);
  EXPECT_EQ(all[0].job.id, "b");
  EXPECT_EQ(all[0].job.state, JobState::running);
  EXPECT_EQ(all[0].job.stage, "ingest");
  EXPECT_EQ(all[1].inputs.at("left"), "left.png");
  EXPECT_EQ(store->max_seq(), 77U);
  const auto by_key = store->find_by_idempotency_key("key-1");
  ASSERT_TRUE(by_key.has_value());
  EXPECT_EQ(by_key->job.id, "a");
  EXPECT_EQ(by_key->fingerprint, "fp-a");
  EXPECT_FALSE(store->find_by_idempotency_key("nope").has_value());
  EXPECT_FALSE(store->get("zzz").has_value());
  ASSERT_TRUE(store->get("a").has_value());
  EXPECT_EQ(store->get("a")->idempotency_key, "key-1");
  EXPECT_EQ(store->get("b")->idempotency_key, "");  // stored as NULL, read back as none
}

TEST_P(JobStoreTest, RefusesDuplicates) {
  const auto store = open();
  store->insert(make("a", "k"));
  store->insert(make("b"));
  store->insert(make("c"));  // several jobs without a key: NULL is not a duplicate
  EXPECT_THROW(store->insert(make("a")), std::runtime_error);
  EXPECT_THROW(store->insert(make("d", "k")), std::runtime_error);
  EXPECT_THROW(store->update(make("missing").job), std::out_of_range);
  EXPECT_EQ(store->all().size(), 3U);  // the refused ones left nothing behind
}

TEST_P(JobStoreTest, KeepsTheSequenceReservationAcrossReopen) {
  {
    const auto store = open();
    EXPECT_EQ(store->reserved_seq(), 0U);
    EXPECT_EQ(store->max_seq(), 0U);
    store->reserve_seq(1024);
    store->reserve_seq(2048);
    store->reserve_seq(1000);  // never lowered
    EXPECT_EQ(store->reserved_seq(), 2048U);
  }
  const auto store = open();
  EXPECT_EQ(store->reserved_seq(), 2048U);
}

TEST_P(JobStoreTest, ListsTheUnfinishedJobsOldestFirst) {
  const auto store = open();
  store->insert(make_in("j1", JobState::succeeded));
  store->insert(make_in("j2", JobState::running));
  store->insert(make_in("j3", JobState::failed));
  store->insert(make_in("j4", JobState::awaiting_canvas));
  store->insert(make_in("j5", JobState::queued));
  store->insert(make_in("j6", JobState::cancelled));
  store->insert(make_in("j7", JobState::paused));
  store->insert(make_in("j8", JobState::interrupted));
  std::vector<std::string> ids;
  for (const auto& j : store->unfinished())
    ids.push_back(j.job.id);
  EXPECT_EQ(ids, (std::vector<std::string>{"j2", "j4", "j5", "j7"}));
  const auto counts = store->count_by_state();
  EXPECT_EQ(counts.size(), 8U);
  EXPECT_EQ(counts.at("awaiting-canvas"), 1);
  EXPECT_EQ(counts.count("nonsense"), 0U);
}

TEST_P(JobStoreTest, VisitsNewestFirstAcrossManyJobsAndStopsWhenAsked) {
  const auto store = open();
  // More than one of PostgreSQL's pages (128 rows), with every third job succeeded.
  constexpr int kJobs = 300;
  for (int i = 0; i < kJobs; ++i) {
    // Numbers as ids: "j" + std::to_string(i) trips GCC 12's -Wstringop-overflow at -O3.
    store->insert(make_in(
        std::to_string(i),
        i % 3 == 0 ? JobState::succeeded : (i % 3 == 1 ? JobState::failed : JobState::queued)));
  }
  std::vector<std::string> seen;
  store->visit_newest(std::nullopt, [&](const protocol::Job& j) {
    seen.push_back(j.id);
    return true;
  });
  ASSERT_EQ(seen.size(), static_cast<std::size_t>(kJobs));
  for (int i = 0; i < kJobs; ++i)
    EXPECT_EQ(seen[static_cast<std::size_t>(i)], std::to_string(kJobs - 1 - i));

  int succeeded = 0, queued = 0, other = 0;
  store->visit_newest(JobState::succeeded, [&](const protocol::Job& j) {
    (j.state == JobState::succeeded ? succeeded : j.state == JobState::queued ? queued : other)++;
    return true;
  });
  EXPECT_EQ(succeeded, kJobs / 3);
  EXPECT_EQ(queued, kJobs / 3);  // unfinished ones come too: their live state may differ
  EXPECT_EQ(other, 0);

  int visited = 0;
  store->visit_newest(std::nullopt, [&](const protocol::Job&) { return ++visited < 5; });
  EXPECT_EQ(visited, 5);
}

TEST_P(JobStoreTest, KeepsDocumentsByteForByte) {
  const auto store = open();
  auto j = make("a");
  // A NUL and non-ASCII text in a user's parameter, and a value JSON numbers round-trip exactly.
  j.inputs["params"] = {{"note", std::string("colour \xE2\x9C\x93 a\0b", 14)}, {"w", 0.1}};
  j.job.error = "line 1\nline 2 \"quoted\"";
  store->insert(j);
  const auto back = store->get("a");
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->inputs, j.inputs);
  EXPECT_EQ(back->job.error, j.job.error);
}

using namespace std::chrono_literals;

// Claims from several connections at once (each a node of its own, as servers sharing the store
// are): every job is taken exactly once. A double claim — two connections reading the same
// oldest row before either marks it — shows as an id counted twice.
TEST_P(JobStoreTest, ClaimsEachJobOnceAmongConcurrentClaimers) {
  constexpr int kJobs = 40;
  constexpr int kNodes = 4;
  {
    const auto store = open();
    for (int i = 0; i < kJobs; ++i)
      store->insert(make("job-" + std::to_string(i)));
  }
  std::vector<std::vector<std::string>> taken(kNodes);
  std::vector<std::string> errors(kNodes);
  std::vector<std::thread> nodes;
  for (int n = 0; n < kNodes; ++n) {
    nodes.emplace_back([&, n] {
      try {
        const auto store = open();
        while (auto claim = store->claim("node-" + std::to_string(n), "model", 60s))
          taken[static_cast<std::size_t>(n)].push_back(claim->job.job.id);
      } catch (const std::exception& e) {
        errors[static_cast<std::size_t>(n)] = e.what();
      }
    });
  }
  for (auto& t : nodes)
    t.join();
  std::map<std::string, int> times;
  for (const auto& ids : taken)
    for (const auto& id : ids)
      ++times[id];
  for (const auto& e : errors)
    EXPECT_EQ(e, "");
  EXPECT_EQ(times.size(), static_cast<std::size_t>(kJobs));
  for (const auto& [id, n] : times)
    EXPECT_EQ(n, 1) << id << " was claimed " << n << " times";
  EXPECT_FALSE(open()->claim("late", "model", 60s).has_value()) << "every job is held";
}

TEST_P(JobStoreTest, ClaimsTheOldestQueuedJobAndHoldsBackPausedOnes) {
  const auto store = open();
  store->insert(make_in("paused", JobState::paused));
  store->insert(make("first"));
  store->insert(make("second"));
  store->insert(make_in("done", JobState::succeeded));
  auto claim = store->claim("a", "model", 60s);
  ASSERT_TRUE(claim.has_value());
  EXPECT_EQ(claim->job.job.id, "first");
  EXPECT_EQ(claim->taken_from, "");
  EXPECT_EQ(claim->job.inputs, make("first").inputs);
  EXPECT_EQ(store->claim("a", "model", 60s)->job.job.id, "second");
  EXPECT_FALSE(store->claim("a", "model", 60s).has_value())
      << "paused and finished jobs are not taken";
  // Resumed (by any node), the paused job is taken next.
  ASSERT_TRUE(store->change_unheld("paused", [](protocol::Job& j) {
    j.state = JobState::queued;
    return true;
  }));
  EXPECT_EQ(store->claim("b", "model", 60s)->job.job.id, "paused");
}

TEST_P(JobStoreTest, AClaimedJobStopsWaitingInTheClaimsOwnWrite) {
  const auto store = open();
  store->insert(make("first"));
  store->insert(make("second"));
  store->insert(make_in("paused", JobState::paused));
  store->insert(make_in("running", JobState::running));
  EXPECT_EQ(store->count_waiting(), 2);
  // The claimer shows the job running before it stores that: the queue is shorter already.
  ASSERT_TRUE(store->claim("a", "model", 60s).has_value());
  EXPECT_EQ(store->count_waiting(), 1);
  ASSERT_TRUE(store->claim("a", "model", 60s).has_value());
  EXPECT_EQ(store->count_waiting(), 0);
}

TEST_P(JobStoreTest, AnExpiredLeaseIsTakenOverAndTheOldHolderWritesNoMore) {
  const auto store = open();
  store->insert(make("a"));
  auto mine = store->claim("old", "model", 300ms);
  ASSERT_TRUE(mine.has_value());
  mine->job.job.state = JobState::running;
  store->update(mine->job.job, "old");
  EXPECT_FALSE(store->claim("new", "model", 60s).has_value()) << "the lease is still running";
  std::this_thread::sleep_for(600ms);
  const auto taken = store->claim("new", "model", 60s);
  ASSERT_TRUE(taken.has_value());
  EXPECT_EQ(taken->taken_from, "old");
  EXPECT_EQ(taken->job.job.state, JobState::running);
  try {
    store->update(mine->job.job, "old");
    FAIL() << "a node whose lease expired wrote the job";
  } catch (const JobNotHeld& e) {
    EXPECT_EQ(e.holder(), "new");
  }
  EXPECT_TRUE(store->renew("old", 60s).held.empty());
  EXPECT_EQ(store->renew("new", 60s).held, std::vector<std::string>{"a"});
  EXPECT_THROW(store->update(make("missing").job, "new"), std::out_of_range);
}

TEST_P(JobStoreTest, ARenewedLeaseIsNotTakenOver) {
  const auto store = open();
  store->insert(make("a"));
  ASSERT_TRUE(store->claim("old", "model", 400ms).has_value());
  for (int i = 0; i < 4; ++i) {
    std::this_thread::sleep_for(200ms);
    EXPECT_EQ(store->renew("old", 400ms).held.size(), 1U);
  }
  EXPECT_FALSE(store->claim("new", "model", 60s).has_value());
}

TEST_P(JobStoreTest, AReleasedJobIsClaimableAtOnce) {
  const auto store = open();
  store->insert(make("a"));
  auto claim = store->claim("a-node", "model", 60s);
  ASSERT_TRUE(claim.has_value());
  claim->job.job.state = JobState::running;  // a stop left it between stages
  store->update(claim->job.job, "a-node", Hold::release);
  const auto again = store->claim("b-node", "model", 60s);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->taken_from, "") << "released, not expired";
  EXPECT_EQ(again->job.job.state, JobState::running);
}

TEST_P(JobStoreTest, ChangesOnlyJobsNobodyHolds) {
  const auto store = open();
  store->insert(make("a"));
  ASSERT_TRUE(store->claim("holder", "model", 60s).has_value());
  bool called = false;
  try {
    (void)store->change_unheld("a", [&](protocol::Job&) { return called = true; });
    FAIL() << "changed a held job";
  } catch (const JobNotHeld& e) {
    EXPECT_EQ(e.holder(), "holder");
  }
  EXPECT_FALSE(called);
  EXPECT_FALSE(store->change_unheld("missing", [](protocol::Job&) { return true; }));
  store->insert(make("b"));
  const auto b = store->change_unheld("b", [](protocol::Job& j) {
    j.state = JobState::cancelled;
    j.error = "cancelled before it started";
    return true;
  });
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(store->get("b")->job.error, "cancelled before it started");
  EXPECT_FALSE(store->claim("other", "model", 60s).has_value()) << "a cancelled job is not taken";
}

TEST_P(JobStoreTest, RequestsReachTheHolderOnceAndACancelIsNotOverwritten) {
  const auto store = open();
  store->insert(make("a"));
  ASSERT_TRUE(store->claim("holder", "model", 60s).has_value());
  EXPECT_TRUE(store->request("a", "holder", JobRequest::cancel));
  EXPECT_TRUE(store->request("a", "holder", JobRequest::resume));
  EXPECT_FALSE(store->request("a", "someone-else", JobRequest::pause));
  const auto renewal = store->renew("holder", 60s);
  ASSERT_EQ(renewal.requests.size(), 1U);
  EXPECT_EQ(renewal.requests[0].first, "a");
  EXPECT_EQ(renewal.requests[0].second, JobRequest::cancel);
  EXPECT_TRUE(store->renew("holder", 60s).requests.empty()) << "a request is delivered once";
}

TEST_P(JobStoreTest, AJobsRequestOutlivesItsHoldersDeath) {
  const auto store = open();
  store->insert(make("a"));
  ASSERT_TRUE(store->claim("dead", "model", 200ms).has_value());
  EXPECT_TRUE(store->request("a", "dead", JobRequest::cancel));
  std::this_thread::sleep_for(400ms);
  const auto taken = store->claim("alive", "model", 60s);
  ASSERT_TRUE(taken.has_value());
  EXPECT_EQ(taken->request, JobRequest::cancel);
}

TEST_P(JobStoreTest, ARestartedNodeReleasesWhatItHeld) {
  const auto store = open();
  store->insert(make("a"));
  store->insert(make("b"));
  ASSERT_TRUE(store->claim("n", "model", 60s).has_value());
  ASSERT_TRUE(store->claim("n", "model", 60s).has_value());
  const auto released = store->release_held("n");
  ASSERT_EQ(released.size(), 2U);
  EXPECT_EQ(released[0].job.id, "a");
  const auto again = store->claim("n", "model", 60s);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->job.job.id, "a");
  EXPECT_EQ(again->taken_from, "");
}

TEST_P(JobStoreTest, ClaimsOnlyJobsTheNodesArmCanRun) {
  const auto store = open();
  auto wants_ur = make("wants-ur");
  wants_ur.job.requested_arm = "ur";
  auto wants_b = make("wants-b");
  wants_b.job.requested_node = "b";
  auto wants_sim_on_a = make("wants-sim-on-a");
  wants_sim_on_a.job.requested_arm = "sim";
  wants_sim_on_a.job.requested_node = "a";
  store->insert(wants_ur);
  store->insert(wants_b);
  store->insert(wants_sim_on_a);
  store->insert(make("any"));
  EXPECT_EQ(store->claim("a", "sim", 60s)->job.job.id, "wants-sim-on-a");
  EXPECT_EQ(store->claim("a", "sim", 60s)->job.job.id, "any");
  EXPECT_FALSE(store->claim("a", "sim", 60s).has_value()) << "the others are for another arm";
  EXPECT_EQ(store->claim("b", "model", 60s)->job.job.id, "wants-b");
  EXPECT_EQ(store->claim("c", "ur", 60s)->job.job.id, "wants-ur");
  EXPECT_EQ(store->get("wants-ur")->job.requested_arm, "ur");
}

TEST_P(JobStoreTest, RegistersNodesAndRefusesALiveNamesake) {
  const auto store = open();
  store->register_node({"studio-1", "home-1", "127.0.0.1:8080", "sim", ""}, 60s);
  store->register_node({"studio-1", "home-1", "127.0.0.1:8081", "sim", ""}, 60s);  // restarted
  try {
    store->register_node({"studio-1", "home-2", "127.0.0.1:9090", "", ""}, 60s);
    FAIL() << "two live nodes share a name";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("studio-1"), std::string::npos) << e.what();
  }
  store->register_node({"studio-2", "home-2", "127.0.0.1:9090", "", ""}, 60s);
  const auto nodes = store->nodes();
  ASSERT_EQ(nodes.size(), 2U);
  EXPECT_EQ(nodes[0].name, "studio-1");
  EXPECT_EQ(nodes[0].address, "127.0.0.1:8081");
  EXPECT_EQ(nodes[0].arm, "sim");
  EXPECT_EQ(nodes[1].arm, "");
  EXPECT_EQ(nodes[0].heartbeat.size(), std::string("2026-12-25T00:00:00.000Z").size())
      << nodes[0].heartbeat;
  // A name whose node stopped beating may be taken by another home.
  std::this_thread::sleep_for(300ms);
  EXPECT_NO_THROW(store->register_node({"studio-1", "home-3", "127.0.0.1:7070", "", ""}, 200ms));
}

INSTANTIATE_TEST_SUITE_P(Backends, JobStoreTest,
                         ::testing::Values(Backend::sqlite, Backend::postgresql),
                         [](const ::testing::TestParamInfo<Backend>& info) {
                           return info.param == Backend::sqlite ? "sqlite" : "postgresql";
                         });

// SQLite only.

TEST(SqliteJobStore, OneServerAtATime) {
  testing::ScratchDir dir;
  const std::string uri = "sqlite:" + (dir / "easel.db").string();
  auto first = open_job_store(parse_store_uri(uri, dir.path()));
  first->lock_for_serving("easel serve pid 1 port 8080");
  const auto second = open_job_store(parse_store_uri(uri, dir.path()));
  try {
    second->lock_for_serving("easel serve pid 2 port 8081");
    FAIL() << "a second server took the store";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("easel serve pid 1 port 8080"), std::string::npos)
        << e.what();
  }
  second->insert(make("a"));  // the store itself stays usable (tools, tests)
  EXPECT_TRUE(first->get("a").has_value());
  first.reset();  // the holder stopped
  EXPECT_NO_THROW(second->lock_for_serving("easel serve pid 2 port 8081"));
}

TEST(SqliteJobStore, GainsTheFleetColumnsWhenMadeBeforeThem) {
  testing::ScratchDir dir;
  const auto file = dir / "easel.db";
  {
    // The jobs table as stores before the fleet made it.
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db,
                           "CREATE TABLE jobs (seq INTEGER PRIMARY KEY AUTOINCREMENT, id TEXT NOT "
                           "NULL UNIQUE, state TEXT NOT NULL, last_seq INTEGER NOT NULL DEFAULT 0, "
                           "idempotency_key TEXT UNIQUE, fingerprint TEXT NOT NULL DEFAULT '', "
                           "inputs TEXT NOT NULL, doc TEXT NOT NULL);",
                           nullptr, nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(db);
  }
  const auto store = open_job_store(parse_store_uri(file.string(), dir.path()));
  store->insert(make("a"));
  EXPECT_EQ(store->claim("n", "model", 60s)->job.job.id, "a");
}

TEST(SqliteJobStore, UsesWal) {
  testing::ScratchDir dir;
  const auto store = open_job_store(parse_store_uri("", dir.path()));
  store->insert(make("a", "k"));
  EXPECT_TRUE(std::filesystem::exists(dir / "easel.db-wal"));
}

TEST(SqliteJobStore, NamesTheFileItCannotOpen) {
  testing::ScratchDir dir;
  try {
    (void)open_job_store(parse_store_uri((dir / "no" / "such" / "easel.db").string(), dir.path()));
    FAIL() << "expected an exception";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("easel.db"), std::string::npos);
  }
}

}  // namespace
}  // namespace easel::server
