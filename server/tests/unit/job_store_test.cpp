// The job store's contract, run against both backends: SQLite in a scratch folder and
// PostgreSQL in a fresh database of a real server (testing::PostgresServer; skipped, saying why,
// when PostgreSQL is not installed). Backend-specific behaviour is at the end.

#include "easel/server/job_store.hpp"

#include <gtest/gtest.h>

#include <algorithm>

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

TEST_P(JobStoreTest, OneServerAtATime) {
  auto first = open();
  first->lock_for_serving("easel serve pid 1 port 8080");
  const auto second = open();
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

INSTANTIATE_TEST_SUITE_P(Backends, JobStoreTest,
                         ::testing::Values(Backend::sqlite, Backend::postgresql),
                         [](const ::testing::TestParamInfo<Backend>& info) {
                           return info.param == Backend::sqlite ? "sqlite" : "postgresql";
                         });

// SQLite only.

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
