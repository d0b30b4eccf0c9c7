// Store URIs: which backend a text names, and how it is shown without its password.

#include <gtest/gtest.h>

#include "easel/server/job_store.hpp"

namespace easel::server {
namespace {

using Kind = StoreLocation::Kind;

TEST(StoreUri, EmptyIsTheDataDirectorysDatabase) {
  const auto w = parse_store_uri("", "data");
  EXPECT_EQ(w.kind, Kind::sqlite);
  EXPECT_EQ(w.file, std::filesystem::path("data") / "easel.db");
}

TEST(StoreUri, PathsAndSqliteUrisAreSqliteFiles) {
  EXPECT_EQ(parse_store_uri("sqlite:/srv/jobs.db", "data").file, "/srv/jobs.db");
  EXPECT_EQ(parse_store_uri("sqlite:rel/jobs.db", "data").file, "rel/jobs.db");
  const auto plain = parse_store_uri("/srv/a:b.db", "data");  // a ':' alone is no scheme
  EXPECT_EQ(plain.kind, Kind::sqlite);
  EXPECT_EQ(plain.file, "/srv/a:b.db");
  EXPECT_THROW((void)parse_store_uri("sqlite:", "data"), StoreError);
}

TEST(StoreUri, PostgresqlUrisKeepTheirTextForLibpqAndHideThePassword) {
  for (const std::string scheme : {"postgresql", "postgres"}) {
    const std::string uri = scheme + "://easel:s3cr%21t@db.example:5433/jobs?sslmode=disable";
    const auto w = parse_store_uri(uri, "data");
    EXPECT_EQ(w.kind, Kind::postgresql);
    EXPECT_EQ(w.conninfo, uri);
    EXPECT_EQ(w.display, scheme + "://easel:***@db.example:5433/jobs?sslmode=disable");
  }
  EXPECT_EQ(redact_store_uri("postgresql://h/db?user=u&password=p%40ss&connect_timeout=2"),
            "postgresql://h/db?user=u&password=***&connect_timeout=2");
  EXPECT_EQ(redact_store_uri("postgresql://u@h/db"), "postgresql://u@h/db");
  EXPECT_EQ(redact_store_uri("postgresql://u:pw@h1:1,h2:2/db"), "postgresql://u:***@h1:1,h2:2/db");
  EXPECT_EQ(redact_store_uri("/srv/a:b@c.db"), "/srv/a:b@c.db");
}

TEST(StoreUri, RefusesWhatItCannotUseNamingItWithoutThePassword) {
  const struct {
    const char* uri;
    const char* named;  // in the message
  } cases[] = {
      {"mysql://u:hunter2@h/db", "unknown scheme 'mysql'"},
      {"postgresql://u:hunter2@h/db?colour=blue", "colour"},
      {"postgresql://u:hunter2%zz@h/db", "postgresql://u:***@h/db"},
  };
  for (const auto& c : cases) {
    try {
      (void)parse_store_uri(c.uri, "data");
      ADD_FAILURE() << "accepted " << c.uri;
    } catch (const StoreError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(c.named), std::string::npos) << what;
      EXPECT_EQ(what.find("hunter2"), std::string::npos) << what;
    }
  }
}

}  // namespace
}  // namespace easel::server
