#include "sqlite_job_store.hpp"

#include <sqlite3.h>

#include <chrono>
#include <ctime>
#include <stdexcept>

#include "store_rows.hpp"

namespace easel::server {
namespace {

class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) {
      throw std::runtime_error(std::string("job store: cannot prepare statement: ") +
                               sqlite3_errmsg(db));
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, const std::string& text) {
    sqlite3_bind_text(stmt_, i, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Statement& bind_null(int i) {
    sqlite3_bind_null(stmt_, i);
    return *this;
  }
  Statement& bind(int i, std::int64_t v) {
    sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  /// true while there is a row.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw std::runtime_error(std::string("job store: ") + sqlite3_errmsg(db_));
  }
  [[nodiscard]] std::string text(int col) const {
    const auto* p = sqlite3_column_text(stmt_, col);
    return p == nullptr ? std::string()
                        : std::string(reinterpret_cast<const char*>(p),
                                      static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col)));
  }
  [[nodiscard]] std::int64_t integer(int col) const { return sqlite3_column_int64(stmt_, col); }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

void bind_optional(Statement& s, int i, const std::optional<std::string>& value) {
  if (value) {
    s.bind(i, *value);
  } else {
    s.bind_null(i);
  }
}

void exec(sqlite3* db, const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err != nullptr ? err : "unknown error";
    sqlite3_free(err);
    throw std::runtime_error("job store: " + msg);
  }
}

constexpr const char* kColumns = kStoredColumns;

StoredJob row(const Statement& s) {
  return decode_stored_job(s.text(0), s.text(1), s.text(2), s.text(3));
}

// The lease clock: milliseconds of the system clock (one server uses a SQLite store at a time,
// so every lease in it was set by this clock).
std::int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

bool has_column(sqlite3* db, const std::string& table, const std::string& column) {
  Statement s(db, "SELECT 1 FROM pragma_table_info(?1) WHERE name = ?2");
  s.bind(1, table).bind(2, column);
  return s.step();
}

// A database made before the fleet columns existed gains them (SQLite has no ADD COLUMN IF NOT
// EXISTS); new columns are NULL, which is what a job nobody holds has.
void add_fleet_columns(sqlite3* db) {
  struct Column {
    const char* name;
    const char* add;
  };
  for (const Column c : {Column{"claimed_by", "ALTER TABLE jobs ADD COLUMN claimed_by TEXT"},
                         Column{"lease_until", "ALTER TABLE jobs ADD COLUMN lease_until INTEGER"},
                         Column{"request", "ALTER TABLE jobs ADD COLUMN request TEXT"},
                         Column{"wants_arm", "ALTER TABLE jobs ADD COLUMN wants_arm TEXT"},
                         Column{"wants_node", "ALTER TABLE jobs ADD COLUMN wants_node TEXT"}}) {
    if (!has_column(db, "jobs", c.name)) exec(db, c.add);
  }
  exec(db,
       "CREATE TABLE IF NOT EXISTS nodes (name TEXT PRIMARY KEY, home TEXT NOT NULL,"
       " address TEXT NOT NULL, arm TEXT NOT NULL, started INTEGER NOT NULL,"
       " heartbeat INTEGER NOT NULL);");
}

// BEGIN IMMEDIATE … COMMIT, rolled back when left by an exception: the write lock is taken at
// the start, so two connections claiming at once are ordered, not both reading the same row.
class WriteTransaction {
 public:
  explicit WriteTransaction(sqlite3* db) : db_(db) { exec(db_, "BEGIN IMMEDIATE"); }
  ~WriteTransaction() {
    if (open_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  WriteTransaction(const WriteTransaction&) = delete;
  WriteTransaction& operator=(const WriteTransaction&) = delete;
  void commit() {
    exec(db_, "COMMIT");
    open_ = false;
  }

 private:
  sqlite3* db_;
  bool open_ = true;
};

std::string rfc3339_from_ms(std::int64_t ms) {
  const std::time_t t = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[32];
  const auto n = std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &tm);
  return std::string(text, n) + "." + std::to_string(1000 + ms % 1000).substr(1) + "Z";
}

}  // namespace

SqliteJobStore::SqliteJobStore(const std::filesystem::path& file) : file_(file) {
  if (sqlite3_open_v2(file.c_str(), &db_,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    const std::string msg = db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw StoreError("job store " + file.string() + ": " + msg);
  }
  sqlite3_busy_timeout(db_, 5000);
  try {
    // WAL: readers do not block the writer; synchronous=NORMAL is durable across process crashes
    // (what restart recovery needs) and loses at most the last transactions on power loss.
    exec(db_, "PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;");
    exec(db_,
         "CREATE TABLE IF NOT EXISTS jobs ("
         " seq INTEGER PRIMARY KEY AUTOINCREMENT,"
         " id TEXT NOT NULL UNIQUE,"
         " state TEXT NOT NULL,"
         " last_seq INTEGER NOT NULL DEFAULT 0,"
         " idempotency_key TEXT UNIQUE,"
         " fingerprint TEXT NOT NULL DEFAULT '',"
         " inputs TEXT NOT NULL,"
         " doc TEXT NOT NULL);");
    // Listing by state and counting (GET /v1/jobs?state=, /metrics) read from here once
    // finished jobs have left the manager's memory.
    exec(db_, "CREATE INDEX IF NOT EXISTS jobs_by_state ON jobs (state, seq);");
    exec(db_,
         "CREATE TABLE IF NOT EXISTS counters (name TEXT PRIMARY KEY, value INTEGER NOT NULL);");
    add_fleet_columns(db_);
  } catch (const std::exception& e) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw StoreError(file.string() + ": " + e.what());
  }
}

SqliteJobStore::~SqliteJobStore() {
  sqlite3_close(db_);
}

void SqliteJobStore::insert(const StoredJob& job) {
  const std::lock_guard lock(mutex_);
  Statement s(db_,
              "INSERT INTO jobs (id, state, last_seq, idempotency_key, fingerprint, inputs, doc, "
              "wants_arm, wants_node) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)");
  s.bind(1, job.job.id).bind(2, std::string(protocol::to_string(job.job.state)));
  s.bind(3, static_cast<std::int64_t>(job.job.last_seq));
  if (job.idempotency_key.empty()) {
    s.bind_null(4);
  } else {
    s.bind(4, job.idempotency_key);
  }
  s.bind(5, job.fingerprint).bind(6, job.inputs.dump()).bind(7, nlohmann::json(job.job).dump());
  bind_optional(s, 8, wanted(job.job.requested_arm));
  bind_optional(s, 9, wanted(job.job.requested_node));
  (void)s.step();
}

void SqliteJobStore::update(const protocol::Job& job, std::string_view node, Hold hold) {
  const std::lock_guard lock(mutex_);
  const std::string release =
      hold == Hold::release ? ", claimed_by = NULL, lease_until = NULL, request = NULL" : "";
  Statement s(db_, ("UPDATE jobs SET state = ?2, last_seq = ?3, doc = ?4" + release +
                    " WHERE id = ?1 AND claimed_by IS ?5")
                       .c_str());
  s.bind(1, job.id).bind(2, std::string(protocol::to_string(job.state)));
  s.bind(3, static_cast<std::int64_t>(job.last_seq)).bind(4, nlohmann::json(job).dump());
  if (node.empty()) {
    s.bind_null(5);
  } else {
    s.bind(5, std::string(node));
  }
  (void)s.step();
  if (sqlite3_changes(db_) == 1) return;
  Statement holder(db_, "SELECT claimed_by FROM jobs WHERE id = ?1");
  holder.bind(1, job.id);
  if (!holder.step()) throw std::out_of_range("job store: no job '" + job.id + "'");
  throw JobNotHeld(job.id, holder.text(0));
}

std::optional<protocol::Job> SqliteJobStore::change_unheld(
    const std::string& id, const std::function<bool(protocol::Job&)>& change) {
  const std::lock_guard lock(mutex_);
  WriteTransaction t(db_);
  protocol::Job job;
  {
    Statement s(db_, "SELECT doc, claimed_by FROM jobs WHERE id = ?1");
    s.bind(1, id);
    if (!s.step()) return std::nullopt;
    if (!s.text(1).empty()) throw JobNotHeld(id, s.text(1));
    job = nlohmann::json::parse(s.text(0)).get<protocol::Job>();
  }
  if (change(job)) {
    Statement w(db_, "UPDATE jobs SET state = ?2, last_seq = ?3, doc = ?4 WHERE id = ?1");
    w.bind(1, job.id).bind(2, std::string(protocol::to_string(job.state)));
    w.bind(3, static_cast<std::int64_t>(job.last_seq)).bind(4, nlohmann::json(job).dump());
    (void)w.step();
  }
  t.commit();
  return job;
}

std::optional<StoredJob> SqliteJobStore::get(const std::string& id) const {
  const std::lock_guard lock(mutex_);
  Statement s(db_, (std::string("SELECT ") + kColumns + " FROM jobs WHERE id = ?1").c_str());
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return row(s);
}

std::optional<StoredJob> SqliteJobStore::find_by_idempotency_key(const std::string& key) const {
  const std::lock_guard lock(mutex_);
  Statement s(
      db_, (std::string("SELECT ") + kColumns + " FROM jobs WHERE idempotency_key = ?1").c_str());
  s.bind(1, key);
  if (!s.step()) return std::nullopt;
  return row(s);
}

std::vector<StoredJob> SqliteJobStore::all() const {
  const std::lock_guard lock(mutex_);
  Statement s(db_, (std::string("SELECT ") + kColumns + " FROM jobs ORDER BY seq").c_str());
  std::vector<StoredJob> out;
  while (s.step())
    out.push_back(row(s));
  return out;
}

std::vector<StoredJob> SqliteJobStore::unfinished() const {
  const std::lock_guard lock(mutex_);
  Statement s(db_, (std::string("SELECT ") + kColumns + " FROM jobs WHERE state IN " +
                    kUnfinishedStates + " ORDER BY seq")
                       .c_str());
  std::vector<StoredJob> out;
  while (s.step())
    out.push_back(row(s));
  return out;
}

void SqliteJobStore::visit_newest(std::optional<protocol::JobState> state,
                                  const std::function<bool(const protocol::Job&)>& visit) const {
  const std::lock_guard lock(mutex_);
  const std::string by_state = std::string("SELECT doc FROM jobs WHERE state = ?1 OR state IN ") +
                               kUnfinishedStates + " ORDER BY seq DESC";
  Statement s(db_, state ? by_state.c_str() : "SELECT doc FROM jobs ORDER BY seq DESC");
  if (state) s.bind(1, std::string(protocol::to_string(*state)));
  while (s.step()) {
    if (!visit(nlohmann::json::parse(s.text(0)).get<protocol::Job>())) return;
  }
}

std::map<std::string, long> SqliteJobStore::count_by_state() const {
  const std::lock_guard lock(mutex_);
  Statement s(db_, "SELECT state, COUNT(*) FROM jobs GROUP BY state");
  std::map<std::string, long> out;
  while (s.step())
    out[s.text(0)] = static_cast<long>(s.integer(1));
  return out;
}

long SqliteJobStore::count_waiting() const {
  const std::lock_guard lock(mutex_);
  Statement s(db_, "SELECT COUNT(*) FROM jobs WHERE state = 'queued' AND claimed_by IS NULL");
  return s.step() ? static_cast<long>(s.integer(0)) : 0;
}

std::uint64_t SqliteJobStore::max_seq() const {
  const std::lock_guard lock(mutex_);
  Statement s(db_, "SELECT COALESCE(MAX(last_seq), 0) FROM jobs");
  return s.step() ? static_cast<std::uint64_t>(s.integer(0)) : 0;
}

void SqliteJobStore::reserve_seq(std::uint64_t up_to) {
  const std::lock_guard lock(mutex_);
  Statement s(db_,
              "INSERT INTO counters (name, value) VALUES ('reserved_seq', ?1) "
              "ON CONFLICT(name) DO UPDATE SET value = MAX(value, excluded.value)");
  s.bind(1, static_cast<std::int64_t>(up_to));
  (void)s.step();
}

std::uint64_t SqliteJobStore::reserved_seq() const {
  const std::lock_guard lock(mutex_);
  Statement s(db_, "SELECT value FROM counters WHERE name = 'reserved_seq'");
  return s.step() ? static_cast<std::uint64_t>(s.integer(0)) : 0;
}

void SqliteJobStore::register_node(const NodeRecord& node, std::chrono::milliseconds lease) {
  const std::lock_guard lock(mutex_);
  const std::int64_t now = now_ms();
  Statement s(db_,
              "INSERT INTO nodes (name, home, address, arm, started, heartbeat) "
              "VALUES (?1, ?2, ?3, ?4, ?5, ?5) ON CONFLICT (name) DO UPDATE SET "
              "home = excluded.home, address = excluded.address, arm = excluded.arm, "
              "started = excluded.started, heartbeat = excluded.heartbeat "
              "WHERE nodes.home = excluded.home OR nodes.heartbeat < ?6");
  s.bind(1, node.name).bind(2, node.home).bind(3, node.address).bind(4, node.arm);
  s.bind(5, now).bind(6, now - lease.count());
  (void)s.step();
  if (sqlite3_changes(db_) == 1) return;
  throw StoreError("job store " + file_.string() + ": the node name '" + node.name +
                   "' is in use by a live server: give this server another --node");
}

std::vector<NodeRecord> SqliteJobStore::nodes() const {
  const std::lock_guard lock(mutex_);
  Statement s(db_, "SELECT name, home, address, arm, heartbeat FROM nodes ORDER BY name");
  std::vector<NodeRecord> out;
  while (s.step())
    out.push_back({s.text(0), s.text(1), s.text(2), s.text(3), rfc3339_from_ms(s.integer(4))});
  return out;
}

std::vector<StoredJob> SqliteJobStore::release_held(std::string_view /*node*/) {
  const std::lock_guard lock(mutex_);
  // One server at a time (lock_for_serving): whoever held a job before this one started is gone.
  WriteTransaction t(db_);
  std::vector<StoredJob> out;
  {
    Statement s(db_, (std::string("SELECT ") + kColumns +
                      " FROM jobs WHERE claimed_by IS NOT NULL ORDER BY seq")
                         .c_str());
    while (s.step())
      out.push_back(row(s));
  }
  exec(db_, "UPDATE jobs SET claimed_by = NULL, lease_until = NULL WHERE claimed_by IS NOT NULL");
  t.commit();
  return out;
}

std::optional<Claim> SqliteJobStore::claim(std::string_view node, std::string_view arm,
                                           std::chrono::milliseconds lease) {
  const std::lock_guard lock(mutex_);
  const std::int64_t now = now_ms();
  WriteTransaction t(db_);
  std::optional<Claim> claim;
  std::int64_t seq = 0;
  {
    Statement s(db_,
                (std::string("SELECT ") + kColumns + ", seq, claimed_by, request FROM jobs WHERE " +
                 claimable_condition("lease_until < ?1", "?2", "?3") + " ORDER BY seq LIMIT 1")
                    .c_str());
    s.bind(1, now).bind(2, std::string(node)).bind(3, std::string(arm));
    if (!s.step()) return std::nullopt;
    claim = Claim{row(s), s.text(5), stored_request(s.text(6).empty(), s.text(6))};
    seq = s.integer(4);
  }
  {
    Statement w(db_,
                "UPDATE jobs SET claimed_by = ?2, lease_until = ?3, request = NULL WHERE seq = ?1");
    w.bind(1, seq).bind(2, std::string(node)).bind(3, now + lease.count());
    (void)w.step();
  }
  t.commit();
  return claim;
}

Renewal SqliteJobStore::renew(std::string_view node, std::chrono::milliseconds lease) {
  const std::lock_guard lock(mutex_);
  const std::int64_t now = now_ms();
  WriteTransaction t(db_);
  Renewal out;
  {
    Statement beat(db_, "UPDATE nodes SET heartbeat = ?2 WHERE name = ?1");
    beat.bind(1, std::string(node)).bind(2, now);
    (void)beat.step();
    Statement s(db_, "SELECT id, request FROM jobs WHERE claimed_by = ?1 ORDER BY seq");
    s.bind(1, std::string(node));
    while (s.step()) {
      out.held.push_back(s.text(0));
      if (auto request = stored_request(s.text(1).empty(), s.text(1)))
        out.requests.emplace_back(s.text(0), *request);
    }
    Statement w(db_, "UPDATE jobs SET lease_until = ?2, request = NULL WHERE claimed_by = ?1");
    w.bind(1, std::string(node)).bind(2, now + lease.count());
    (void)w.step();
  }
  t.commit();
  return out;
}

bool SqliteJobStore::request(const std::string& id, std::string_view holder, JobRequest what) {
  const std::lock_guard lock(mutex_);
  Statement s(db_,
              "UPDATE jobs SET request = CASE WHEN request = 'cancel' THEN request ELSE ?3 END "
              "WHERE id = ?1 AND claimed_by = ?2");
  s.bind(1, id).bind(2, std::string(holder)).bind(3, std::string(to_string(what)));
  (void)s.step();
  return sqlite3_changes(db_) == 1;
}

void SqliteJobStore::lock_for_serving(std::string_view holder) {
  try {
    serving_.emplace(core::FolderLock::acquire(file_.string() + ".lock", holder));
  } catch (const core::FolderBusy& e) {
    throw StoreError("job store " + file_.string() + " is in use by " +
                     (e.holder().empty() ? std::string("another process") : e.holder()));
  } catch (const std::exception& e) {
    throw StoreError("job store " + file_.string() + ": " + e.what());
  }
}

}  // namespace easel::server
