#include "postgres_job_store.hpp"

#include <chrono>
#include <limits>
#include <thread>

#include "pg_schema.hpp"
#include "store_rows.hpp"

namespace easel::server {
namespace {

// Jobs read per round trip by visit_newest: a page of GET /v1/jobs rarely needs more.
constexpr int kVisitPage = 128;

const std::string kSelect = std::string("SELECT ") + kStoredColumns + " FROM jobs";

std::vector<StoredJob> stored_rows(const pg::Result& r) {
  std::vector<StoredJob> out;
  out.reserve(static_cast<std::size_t>(r.rows()));
  for (int i = 0; i < r.rows(); ++i)
    out.push_back(decode_stored_job(r.text(i, 0), r.text(i, 1), r.text(i, 2), r.text(i, 3)));
  return out;
}

std::optional<StoredJob> first(const pg::Result& r) {
  if (r.rows() == 0) return std::nullopt;
  return decode_stored_job(r.text(0, 0), r.text(0, 1), r.text(0, 2), r.text(0, 3));
}

std::string number(std::uint64_t v) {
  return std::to_string(v);
}

std::string milliseconds(std::chrono::milliseconds d) {
  return std::to_string(d.count());
}

// `lease` from now on the database's clock, as SQL with the lease in parameter $N.
std::string lease_from_now(int n) {
  return "now() + $" + std::to_string(n) + "::bigint * interval '1 millisecond'";
}

// Why a fenced write changed no row: the job is absent or another node holds it.
[[noreturn]] void refuse_write(pg::Connection& c, const std::string& id) {
  const auto r = c.exec("SELECT claimed_by FROM jobs WHERE id = $1", {id});
  if (r.rows() == 0) throw std::out_of_range("job store: no job '" + id + "'");
  throw JobNotHeld(id, r.null(0, 0) ? std::string() : r.text(0, 0));
}

pg::Param node_param(std::string_view node) {
  return node.empty() ? pg::Param() : pg::Param(std::string(node));
}

}  // namespace

PostgresJobStore::PostgresJobStore(const std::string& conninfo, const std::string& display)
    : c_(conninfo, display) {
  schema_version_ = pg::migrate(c_);
}

void PostgresJobStore::insert(const StoredJob& job) {
  const std::lock_guard lock(mutex_);
  (void)c_.exec(
      "INSERT INTO jobs (id, state, last_seq, idempotency_key, fingerprint, inputs, doc, "
      "wants_arm, wants_node) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9)",
      {job.job.id, std::string(protocol::to_string(job.job.state)), number(job.job.last_seq),
       job.idempotency_key.empty() ? pg::Param() : pg::Param(job.idempotency_key), job.fingerprint,
       job.inputs.dump(), nlohmann::json(job.job).dump(), wanted(job.job.requested_arm),
       wanted(job.job.requested_node)});
}

void PostgresJobStore::update(const protocol::Job& job, std::string_view node, Hold hold) {
  const std::lock_guard lock(mutex_);
  const std::string release =
      hold == Hold::release ? ", claimed_by = NULL, lease_until = NULL, request = NULL" : "";
  const auto r = c_.exec(("UPDATE jobs SET state = $2, last_seq = $3, doc = $4" + release +
                          " WHERE id = $1 AND claimed_by IS NOT DISTINCT FROM $5")
                             .c_str(),
                         {job.id, std::string(protocol::to_string(job.state)), number(job.last_seq),
                          nlohmann::json(job).dump(), node_param(node)});
  if (r.affected() != 1) refuse_write(c_, job.id);
}

std::optional<protocol::Job> PostgresJobStore::change_unheld(
    const std::string& id, const std::function<bool(protocol::Job&)>& change) {
  const std::lock_guard lock(mutex_);
  pg::Transaction t(c_);
  const auto r = c_.exec("SELECT doc, claimed_by FROM jobs WHERE id = $1 FOR UPDATE", {id});
  if (r.rows() == 0) return std::nullopt;
  if (!r.null(0, 1)) throw JobNotHeld(id, r.text(0, 1));
  auto job = nlohmann::json::parse(r.text(0, 0)).get<protocol::Job>();
  if (change(job)) {
    (void)c_.exec("UPDATE jobs SET state = $2, last_seq = $3, doc = $4 WHERE id = $1",
                  {job.id, std::string(protocol::to_string(job.state)), number(job.last_seq),
                   nlohmann::json(job).dump()});
  }
  t.commit();
  return job;
}

std::optional<StoredJob> PostgresJobStore::get(const std::string& id) const {
  const std::lock_guard lock(mutex_);
  return first(c_.exec((kSelect + " WHERE id = $1").c_str(), {id}));
}

std::optional<StoredJob> PostgresJobStore::find_by_idempotency_key(const std::string& key) const {
  const std::lock_guard lock(mutex_);
  return first(c_.exec((kSelect + " WHERE idempotency_key = $1").c_str(), {key}));
}

std::vector<StoredJob> PostgresJobStore::all() const {
  const std::lock_guard lock(mutex_);
  return stored_rows(c_.exec((kSelect + " ORDER BY seq").c_str()));
}

std::vector<StoredJob> PostgresJobStore::unfinished() const {
  const std::lock_guard lock(mutex_);
  return stored_rows(
      c_.exec((kSelect + " WHERE state IN " + kUnfinishedStates + " ORDER BY seq").c_str()));
}

void PostgresJobStore::visit_newest(std::optional<protocol::JobState> state,
                                    const std::function<bool(const protocol::Job&)>& visit) const {
  const std::lock_guard lock(mutex_);
  // Keyset pages (seq below the last one seen): each page is one short statement, and jobs
  // submitted meanwhile, with higher seq, neither shift the pages nor appear twice.
  const std::string sql =
      std::string("SELECT seq, doc FROM jobs WHERE seq < $1") +
      (state ? std::string(" AND (state = $2 OR state IN ") + kUnfinishedStates + ")"
             : std::string()) +
      " ORDER BY seq DESC LIMIT " + std::to_string(kVisitPage);
  std::int64_t before = std::numeric_limits<std::int64_t>::max();
  for (;;) {
    const auto r = state ? c_.exec(sql.c_str(), {std::to_string(before),
                                                 std::string(protocol::to_string(*state))})
                         : c_.exec(sql.c_str(), {std::to_string(before)});
    for (int i = 0; i < r.rows(); ++i) {
      before = r.integer(i, 0);
      if (!visit(nlohmann::json::parse(r.text(i, 1)).get<protocol::Job>())) return;
    }
    if (r.rows() < kVisitPage) return;
  }
}

std::map<std::string, long> PostgresJobStore::count_by_state() const {
  const std::lock_guard lock(mutex_);
  const auto r = c_.exec("SELECT state, COUNT(*) FROM jobs GROUP BY state");
  std::map<std::string, long> out;
  for (int i = 0; i < r.rows(); ++i)
    out[r.text(i, 0)] = static_cast<long>(r.integer(i, 1));
  return out;
}

long PostgresJobStore::count_waiting() const {
  const std::lock_guard lock(mutex_);
  return static_cast<long>(
      c_.exec("SELECT COUNT(*) FROM jobs WHERE state = 'queued' AND claimed_by IS NULL")
          .integer(0, 0));
}

std::uint64_t PostgresJobStore::max_seq() const {
  const std::lock_guard lock(mutex_);
  return static_cast<std::uint64_t>(
      c_.exec("SELECT COALESCE(MAX(last_seq), 0) FROM jobs").integer(0, 0));
}

void PostgresJobStore::reserve_seq(std::uint64_t up_to) {
  const std::lock_guard lock(mutex_);
  (void)c_.exec(
      "INSERT INTO counters (name, value) VALUES ('reserved_seq', $1) "
      "ON CONFLICT (name) DO UPDATE SET value = GREATEST(counters.value, excluded.value)",
      {number(up_to)});
}

std::uint64_t PostgresJobStore::reserved_seq() const {
  const std::lock_guard lock(mutex_);
  const auto r = c_.exec("SELECT value FROM counters WHERE name = 'reserved_seq'");
  return r.rows() == 0 ? 0 : static_cast<std::uint64_t>(r.integer(0, 0));
}

void PostgresJobStore::register_node(const NodeRecord& node, std::chrono::milliseconds lease) {
  const std::lock_guard lock(mutex_);
  // The same home is this node again (its data directory's lock says the old process is gone);
  // another home may take the name only from a node that stopped beating.
  const auto r = c_.exec(
      "INSERT INTO nodes (name, home, address, arm) VALUES ($1, $2, $3, $4) "
      "ON CONFLICT (name) DO UPDATE SET home = excluded.home, address = excluded.address, "
      "arm = excluded.arm, started = now(), heartbeat = now() "
      "WHERE nodes.home = excluded.home OR nodes.heartbeat < now() - $5::bigint * interval '1 "
      "millisecond'",
      {node.name, node.home, node.address, node.arm, milliseconds(lease)});
  if (r.affected() == 1) return;
  const auto held = c_.exec(
      "SELECT address, round(extract(epoch FROM now() - heartbeat) * 1000)::bigint "
      "FROM nodes WHERE name = $1",
      {node.name});
  const std::string who = held.rows() == 0 ? std::string("another server")
                                           : "the server at " + held.text(0, 0) +
                                                 " (its heartbeat " + held.text(0, 1) + " ms ago)";
  throw StoreError("job store " + c_.display() + ": the node name '" + node.name +
                   "' is in use by " + who + ": give this server another --node");
}

std::vector<NodeRecord> PostgresJobStore::nodes() const {
  const std::lock_guard lock(mutex_);
  const auto r = c_.exec(
      "SELECT name, home, address, arm, "
      "to_char(heartbeat AT TIME ZONE 'UTC', 'YYYY-MM-DD\"T\"HH24:MI:SS.MS\"Z\"') "
      "FROM nodes ORDER BY name");
  std::vector<NodeRecord> out;
  for (int i = 0; i < r.rows(); ++i)
    out.push_back({r.text(i, 0), r.text(i, 1), r.text(i, 2), r.text(i, 3), r.text(i, 4)});
  return out;
}

std::vector<StoredJob> PostgresJobStore::release_held(std::string_view node) {
  const std::lock_guard lock(mutex_);
  return stored_rows(c_.exec((std::string("UPDATE jobs SET claimed_by = NULL, lease_until = NULL "
                                          "WHERE claimed_by = $1 RETURNING ") +
                              kStoredColumns)
                                 .c_str(),
                             {std::string(node)}));
}

std::optional<Claim> PostgresJobStore::claim(std::string_view node, std::string_view arm,
                                             std::chrono::milliseconds lease) {
  const std::lock_guard lock(mutex_);
  // One statement: the row is locked by the first claimer, and SKIP LOCKED lets the others pass
  // on to the next job rather than wait for it (and then find it taken).
  const std::string sql = "WITH next AS (SELECT seq, claimed_by, request FROM jobs WHERE " +
                          claimable_condition("lease_until < now()", "$1", "$3") +
                          " ORDER BY seq LIMIT 1 FOR UPDATE SKIP LOCKED) "
                          "UPDATE jobs j SET claimed_by = $1, lease_until = " +
                          lease_from_now(2) +
                          ", request = NULL FROM next WHERE j.seq = next.seq RETURNING j.doc, "
                          "j.idempotency_key, j.fingerprint, j.inputs, next.claimed_by, "
                          "next.request";
  const auto r = c_.exec(sql.c_str(), {std::string(node), milliseconds(lease), std::string(arm)});
  if (r.rows() == 0) return std::nullopt;
  Claim claim{decode_stored_job(r.text(0, 0), r.text(0, 1), r.text(0, 2), r.text(0, 3)),
              r.null(0, 4) ? std::string() : r.text(0, 4),
              stored_request(r.null(0, 5), r.text(0, 5))};
  return claim;
}

Renewal PostgresJobStore::renew(std::string_view node, std::chrono::milliseconds lease) {
  const std::lock_guard lock(mutex_);
  pg::Transaction t(c_);
  (void)c_.exec("UPDATE nodes SET heartbeat = now() WHERE name = $1", {std::string(node)});
  // The requests as they were before this statement cleared them (RETURNING shows the new row).
  const auto r = c_.exec(("WITH mine AS (SELECT id, request FROM jobs WHERE claimed_by = $1 FOR "
                          "UPDATE) UPDATE jobs j SET lease_until = " +
                          lease_from_now(2) +
                          ", request = NULL FROM mine WHERE j.id = mine.id RETURNING j.id, "
                          "mine.request")
                             .c_str(),
                         {std::string(node), milliseconds(lease)});
  t.commit();
  Renewal out;
  for (int i = 0; i < r.rows(); ++i) {
    out.held.push_back(r.text(i, 0));
    if (auto request = stored_request(r.null(i, 1), r.text(i, 1)))
      out.requests.emplace_back(r.text(i, 0), *request);
  }
  return out;
}

bool PostgresJobStore::request(const std::string& id, std::string_view holder, JobRequest what) {
  const std::lock_guard lock(mutex_);
  // A cancel is never overwritten by a later pause or resume.
  return c_.exec(
               "UPDATE jobs SET request = CASE WHEN request = 'cancel' THEN request ELSE $3 END "
               "WHERE id = $1 AND claimed_by = $2",
               {id, std::string(holder), std::string(to_string(what))})
             .affected() == 1;
}

void PostgresJobStore::lock_for_serving(std::string_view /*holder*/) {
  // Servers sharing a PostgreSQL store claim jobs one by one: there is nothing to take.
}

}  // namespace easel::server
