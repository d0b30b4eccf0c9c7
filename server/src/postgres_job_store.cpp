#include "postgres_job_store.hpp"

#include <chrono>
#include <limits>
#include <thread>

#include "pg_schema.hpp"
#include "store_rows.hpp"

namespace easel::server {
namespace {

// "easelSrv" in ASCII: held by the one server using the database (lock_for_serving).
constexpr const char* kServingLock = "7305246950017954422";
// How long lock_for_serving waits for a holder that is going away.
constexpr std::chrono::seconds kServingLockWait{2};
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

}  // namespace

PostgresJobStore::PostgresJobStore(const std::string& conninfo, const std::string& display)
    : c_(conninfo, display) {
  schema_version_ = pg::migrate(c_);
  // A session lock dies with its connection: a server whose connection was made again holds it
  // again before its next statement, or learns that another server took the database meanwhile.
  c_.on_reconnect = [this] {
    if (!holder_.empty()) take_serving_lock();
  };
}

void PostgresJobStore::insert(const StoredJob& job) {
  const std::lock_guard lock(mutex_);
  (void)c_.exec(
      "INSERT INTO jobs (id, state, last_seq, idempotency_key, fingerprint, inputs, doc) "
      "VALUES ($1, $2, $3, $4, $5, $6, $7)",
      {job.job.id, std::string(protocol::to_string(job.job.state)), number(job.job.last_seq),
       job.idempotency_key.empty() ? pg::Param() : pg::Param(job.idempotency_key), job.fingerprint,
       job.inputs.dump(), nlohmann::json(job.job).dump()});
}

void PostgresJobStore::update(const protocol::Job& job) {
  const std::lock_guard lock(mutex_);
  const auto r = c_.exec("UPDATE jobs SET state = $2, last_seq = $3, doc = $4 WHERE id = $1",
                         {job.id, std::string(protocol::to_string(job.state)), number(job.last_seq),
                          nlohmann::json(job).dump()});
  if (r.affected() != 1) throw std::out_of_range("job store: no job '" + job.id + "'");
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

void PostgresJobStore::lock_for_serving(std::string_view holder) {
  const std::lock_guard lock(mutex_);
  holder_ = holder;
  try {
    take_serving_lock();
  } catch (...) {
    holder_.clear();
    throw;
  }
}

void PostgresJobStore::take_serving_lock() {
  (void)c_.exec("SELECT set_config('application_name', $1, false)", {holder_});
  // A server that just stopped closed its connection, but its backend may not have exited and
  // released the lock yet (milliseconds): a restart right after a stop waits for it, briefly.
  const auto deadline = std::chrono::steady_clock::now() + kServingLockWait;
  for (;;) {
    if (c_.exec("SELECT pg_try_advisory_lock($1::bigint)", {kServingLock}).text(0, 0) == "t")
      return;
    if (std::chrono::steady_clock::now() >= deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  // Who has it: the lock's session, found through pg_locks (a bigint key is split into classid,
  // the high half, and objid, the low half, with objsubid 1).
  const auto r = c_.exec(
      "SELECT a.application_name, COALESCE(host(a.client_addr), 'a local socket') "
      "FROM pg_locks l JOIN pg_stat_activity a ON a.pid = l.pid "
      "WHERE l.locktype = 'advisory' AND l.granted AND l.objsubid = 1 "
      "AND l.database = (SELECT oid FROM pg_database WHERE datname = current_database()) "
      "AND ((l.classid::bigint << 32) | l.objid::bigint) = $1::bigint",
      {kServingLock});
  const std::string who =
      r.rows() == 0 ? std::string("another server") : "'" + r.text(0, 0) + "' from " + r.text(0, 1);
  throw StoreError("job store " + c_.display() + " is in use by " + who +
                   ": one easel serve per store until servers claim jobs (docs/fleet.md)");
}

}  // namespace easel::server
