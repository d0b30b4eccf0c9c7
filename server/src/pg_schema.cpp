#include "pg_schema.hpp"

#include <array>
#include <string>

namespace easel::server::pg {
namespace {

// "easelSc1" in ASCII. Advisory locks are per database, so this one orders the servers that
// start on the same database and nobody else.
constexpr const char* kMigrationLock = "7305246950017950513";

// The JSON documents are TEXT, as in the SQLite store: byte for byte what nlohmann wrote (jsonb
// would refuse a \u0000 a user put into a parameter, and reorders keys).
constexpr const char* kJobsAndCounters = R"sql(
CREATE TABLE jobs (
  seq BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  id TEXT NOT NULL UNIQUE,
  state TEXT NOT NULL,
  last_seq BIGINT NOT NULL DEFAULT 0,
  idempotency_key TEXT UNIQUE,
  fingerprint TEXT NOT NULL DEFAULT '',
  inputs TEXT NOT NULL,
  doc TEXT NOT NULL);
CREATE INDEX jobs_by_state ON jobs (state, seq);
CREATE TABLE counters (name TEXT PRIMARY KEY, value BIGINT NOT NULL);
)sql";

// A fleet (docs/fleet.md): who holds each job until when (the database's clock, so the nodes'
// clocks need not agree), what another node asked of it, and the registered nodes.
constexpr const char* kClaimsAndNodes = R"sql(
ALTER TABLE jobs ADD COLUMN claimed_by TEXT, ADD COLUMN lease_until TIMESTAMPTZ,
  ADD COLUMN request TEXT;
CREATE INDEX jobs_by_holder ON jobs (claimed_by) WHERE claimed_by IS NOT NULL;
CREATE TABLE nodes (
  name TEXT PRIMARY KEY,
  home TEXT NOT NULL,
  address TEXT NOT NULL,
  arm TEXT NOT NULL,
  started TIMESTAMPTZ NOT NULL DEFAULT now(),
  heartbeat TIMESTAMPTZ NOT NULL DEFAULT now());
)sql";

// What a job asks to be painted with: an arm kind, a node by name (NULL: any).
constexpr const char* kArmRequests = R"sql(
ALTER TABLE jobs ADD COLUMN wants_arm TEXT, ADD COLUMN wants_node TEXT;
)sql";

constexpr std::array kMigrations{
    Migration{1, "jobs and counters", kJobsAndCounters},
    Migration{2, "claims, leases and nodes", kClaimsAndNodes},
    Migration{3, "arm requests", kArmRequests},
};

}  // namespace

std::span<const Migration> migrations() {
  return kMigrations;
}

int migrate(Connection& c, std::span<const Migration> list) {
  const int known = static_cast<int>(list.size());
  for (;;) {
    Transaction t(c);
    (void)c.exec("SELECT pg_advisory_xact_lock($1::bigint)", {kMigrationLock});
    // Under the lock: two servers creating it at once would collide in the catalogue.
    (void)c.exec(
        "CREATE TABLE IF NOT EXISTS schema_version (version INTEGER PRIMARY KEY,"
        " description TEXT NOT NULL, applied TIMESTAMPTZ NOT NULL DEFAULT now())");
    const int current = static_cast<int>(
        c.exec("SELECT COALESCE(MAX(version), 0) FROM schema_version").integer(0, 0));
    if (current > known) {
      throw StoreError("job store " + c.display() + ": its schema is at version " +
                       std::to_string(current) + ", newer than this easel knows (" +
                       std::to_string(known) + "): run a newer easel");
    }
    if (current == known) {
      t.commit();
      return current;
    }
    const Migration& next = list[static_cast<std::size_t>(current)];
    c.exec_script(next.sql);
    (void)c.exec("INSERT INTO schema_version (version, description) VALUES ($1, $2)",
                 {std::to_string(next.version), next.description});
    t.commit();
  }
}

}  // namespace easel::server::pg
