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

// The fleet's events (event_log.hpp): numbered by one sequence that starts above every number a
// server handed out before, and appended under a transaction-scoped advisory lock ("easelEv1"),
// so numbers commit in their order and a reader reading "after n" never misses a smaller one
// committed later. The NOTIFY wakes the readers; the table is the record. A job's snapshot or arm
// state replaces the one before it.
constexpr const char* kEvents = R"sql(
CREATE SEQUENCE events_seq;
SELECT setval('events_seq', GREATEST(1,
  (SELECT COALESCE(MAX(value), 0) FROM counters WHERE name = 'reserved_seq'),
  (SELECT COALESCE(MAX(last_seq), 0) FROM jobs)));
CREATE TABLE events (
  seq BIGINT PRIMARY KEY,
  job TEXT NOT NULL,
  kind TEXT NOT NULL,
  doc TEXT NOT NULL,
  png BYTEA,
  node TEXT NOT NULL,
  created TIMESTAMPTZ NOT NULL DEFAULT now());
CREATE INDEX events_latest ON events (job, kind, seq) WHERE kind <> 'event';
CREATE INDEX events_by_age ON events (created);
CREATE FUNCTION easel_append_event(p_job TEXT, p_kind TEXT, p_doc TEXT, p_png BYTEA,
                                   p_node TEXT) RETURNS BIGINT LANGUAGE plpgsql AS $$
DECLARE
  n BIGINT;
BEGIN
  PERFORM pg_advisory_xact_lock(7305246950017037873);
  n := nextval('events_seq');
  INSERT INTO events (seq, job, kind, doc, png, node) VALUES (n, p_job, p_kind, p_doc, p_png, p_node);
  -- Snapshots (10 a second, with their picture) and arm states are latest-wins: the one before
  -- goes now, not at the next prune (a reader that had not read it skips it, as a slow client does).
  IF p_kind <> 'event' THEN
    DELETE FROM events WHERE job = p_job AND kind = p_kind AND seq < n;
  END IF;
  PERFORM pg_notify('easel_events', '');
  RETURN n;
END
$$;
)sql";

constexpr std::array kMigrations{
    Migration{1, "jobs and counters", kJobsAndCounters},
    Migration{2, "claims, leases and nodes", kClaimsAndNodes},
    Migration{3, "arm requests", kArmRequests},
    Migration{4, "the fleet's events", kEvents},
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
