#include "easel/server/job_store.hpp"

#include <gtest/gtest.h>

#include "easel/testing/test_support.hpp"

namespace easel::server {
namespace {

StoredJob make(const std::string& id, const std::string& key = "") {
  StoredJob j;
  j.job.id = id;
  j.job.created = j.job.updated = "2026-01-01T00:00:00Z";
  j.idempotency_key = key;
  j.fingerprint = "fp-" + id;
  j.inputs = {{"left", "left.png"}, {"params", nlohmann::json::object()}};
  return j;
}

TEST(JobStore, PersistsAcrossReopenInSubmissionOrder) {
  testing::ScratchDir dir;
  {
    JobStore store(dir / "easel.db");
    store.insert(make("b"));
    store.insert(make("a", "key-1"));
    auto job = make("b").job;
    job.state = protocol::JobState::running;
    job.stage = "ingest";
    job.last_seq = 77;
    store.update(job);
  }
  JobStore store(dir / "easel.db");
  const auto all = store.all();
  ASSERT_EQ(all.size(), 2U);
  EXPECT_EQ(all[0].job.id, "b");
  EXPECT_EQ(all[0].job.state, protocol::JobState::running);
  EXPECT_EQ(all[0].job.stage, "ingest");
  EXPECT_EQ(all[1].inputs.at("left"), "left.png");
  EXPECT_EQ(store.max_seq(), 77U);
  const auto by_key = store.find_by_idempotency_key("key-1");
  ASSERT_TRUE(by_key.has_value());
  EXPECT_EQ(by_key->job.id, "a");
  EXPECT_EQ(by_key->fingerprint, "fp-a");
  EXPECT_FALSE(store.find_by_idempotency_key("nope").has_value());
  EXPECT_FALSE(store.get("zzz").has_value());
}

TEST(JobStore, UsesWalAndRefusesDuplicates) {
  testing::ScratchDir dir;
  JobStore store(dir / "easel.db");
  store.insert(make("a", "k"));
  EXPECT_TRUE(std::filesystem::exists(dir / "easel.db-wal"));
  EXPECT_THROW(store.insert(make("a")), std::runtime_error);
  EXPECT_THROW(store.insert(make("c", "k")), std::runtime_error);
  EXPECT_THROW(store.update(make("missing").job), std::out_of_range);
}

TEST(JobStore, KeepsTheSequenceReservationAcrossReopen) {
  testing::ScratchDir dir;
  {
    JobStore store(dir / "easel.db");
    EXPECT_EQ(store.reserved_seq(), 0U);
    store.reserve_seq(1024);
    store.reserve_seq(2048);
    store.reserve_seq(1000);  // never lowered
    EXPECT_EQ(store.reserved_seq(), 2048U);
  }
  JobStore store(dir / "easel.db");
  EXPECT_EQ(store.reserved_seq(), 2048U);
}

TEST(JobStore, NamesTheFileItCannotOpen) {
  testing::ScratchDir dir;
  try {
    JobStore store(dir / "no" / "such" / "dir" / "easel.db");
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("easel.db"), std::string::npos);
  }
}

}  // namespace
}  // namespace easel::server
