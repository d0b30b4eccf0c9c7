// What only the PostgreSQL job store does: versioned migrations under a lock, connection errors
// that name the store without its password, and a connection made again after it was lost.
// Against a real server (testing::PostgresServer); skipped, saying why, without PostgreSQL.

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <thread>

#include "easel/server/job_store.hpp"
#include "easel/testing/postgres_server.hpp"
#include "pg_connection.hpp"
#include "pg_schema.hpp"

namespace easel::server {
namespace {

using Clock = std::chrono::steady_clock;

std::string database_of(const std::string& uri) {
  return uri.substr(uri.rfind('/') + 1);
}

std::unique_ptr<JobStore> open(const std::string& uri) {
  return open_job_store(parse_store_uri(uri, "unused"));
}

TEST(PostgresJobStore, AppliesEachMigrationOnceWhenServersStartTogether) {
  EASEL_REQUIRE_POSTGRES(pg);
  const std::string uri = pg->create_database();
  constexpr int kServers = 4;
  std::vector<std::thread> servers;
  std::vector<std::string> errors(kServers);
  for (int i = 0; i < kServers; ++i) {
    servers.emplace_back([&, i] {
      try {
        (void)open(uri);
      } catch (const std::exception& e) {
        errors[static_cast<std::size_t>(i)] = e.what();
      }
    });
  }
  for (auto& t : servers)
    t.join();
  for (const auto& e : errors)
    EXPECT_EQ(e, "");
  const std::string db = database_of(uri);
  const auto known = std::to_string(pg::migrations().size());
  EXPECT_EQ(pg->query(db, "SELECT count(*) FROM schema_version"), known);
  EXPECT_EQ(pg->query(db, "SELECT max(version) FROM schema_version"), known);
  for (std::size_t i = 0; i < pg::migrations().size(); ++i)
    EXPECT_EQ(pg::migrations()[i].version, static_cast<int>(i + 1));
  (void)open(uri);  // a restart applies nothing more
  EXPECT_EQ(pg->query(db, "SELECT count(*) FROM schema_version"), known);
}

TEST(PostgresJobStore, AFailedMigrationLeavesNothingBehind) {
  EASEL_REQUIRE_POSTGRES(pg);
  const std::string uri = pg->create_database();
  pg::Connection c(uri, "test");
  const std::array<pg::Migration, 2> list{
      pg::Migration{1, "one table", "CREATE TABLE first (x INTEGER)"},
      pg::Migration{2, "half of it fails",
                    "CREATE TABLE second (x INTEGER); INSERT INTO second VALUES ('not a number')"},
  };
  EXPECT_THROW((void)pg::migrate(c, list), pg::QueryError);
  const std::string db = database_of(uri);
  EXPECT_EQ(pg->query(db, "SELECT max(version) FROM schema_version"), "1");
  EXPECT_EQ(pg->query(db, "SELECT to_regclass('second') IS NULL"), "t");
  EXPECT_EQ(pg->query(db, "SELECT to_regclass('first') IS NULL"), "f");
}

TEST(PostgresJobStore, RefusesASchemaNewerThanItKnows) {
  EASEL_REQUIRE_POSTGRES(pg);
  const std::string uri = pg->create_database();
  (void)open(uri);
  (void)pg->query(database_of(uri),
                  "INSERT INTO schema_version (version, description) VALUES (99, 'from later')");
  try {
    (void)open(uri);
    FAIL() << "opened a schema from a newer easel";
  } catch (const StoreError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("version 99"), std::string::npos) << what;
    EXPECT_NE(what.find("newer"), std::string::npos) << what;
    EXPECT_EQ(what.find(pg->password()), std::string::npos) << what;
  }
}

TEST(PostgresJobStore, ConnectionErrorsNameTheStoreButNotThePassword) {
  EASEL_REQUIRE_POSTGRES(pg);
  const std::string db = pg->create_database();
  const std::string wrong = "postgresql://" + pg->user() + ":not-" + pg->password() +
                            "@127.0.0.1:" + std::to_string(pg->port()) + "/" + database_of(db);
  const std::string cases[] = {
      wrong,                                        // refused: bad password
      db + "_absent",                               // no such database
      "postgresql://easel:secret-1@127.0.0.1:1/x",  // nothing listens on port 1
  };
  for (const auto& uri : cases) {
    const auto start = Clock::now();
    try {
      (void)open(uri);
      ADD_FAILURE() << "connected to " << redact_store_uri(uri);
    } catch (const StoreError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(redact_store_uri(uri)), std::string::npos) << what;
      EXPECT_NE(what.find("cannot connect"), std::string::npos) << what;
      EXPECT_EQ(what.find(pg->password()), std::string::npos) << what;
      EXPECT_EQ(what.find("secret-1"), std::string::npos) << what;
    }
    EXPECT_LT(Clock::now() - start, std::chrono::seconds(10));
  }
}

TEST(PostgresJobStore, MakesALostConnectionAgain) {
  EASEL_REQUIRE_POSTGRES(pg);
  const std::string uri = pg->create_database();
  const auto store = open(uri);
  StoredJob job;
  job.job.id = "a";
  store->insert(job);
  // What a restarted server or a network cut does to the store's session (pg->query runs on a
  // connection of its own, which it spares).
  EXPECT_EQ(pg->query(database_of(uri),
                      "SELECT count(pg_terminate_backend(pid, 5000)) FROM pg_stat_activity "
                      "WHERE datname = current_database() AND pid <> pg_backend_pid()"),
            "1");
  // The first statement after the cut may be the one that finds it; the next one works.
  bool worked = false;
  for (int i = 0; i < 2 && !worked; ++i) {
    try {
      worked = store->get("a").has_value();
    } catch (const StoreError&) {
    }
  }
  EXPECT_TRUE(worked);
  EXPECT_TRUE(store->claim("n", "model", std::chrono::seconds(60)).has_value());
}

}  // namespace
}  // namespace easel::server
