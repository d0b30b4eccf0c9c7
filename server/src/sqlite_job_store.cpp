#include "sqlite_job_store.hpp"

#include <sqlite3.h>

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
              "INSERT INTO jobs (id, state, last_seq, idempotency_key, fingerprint, inputs, doc) "
              "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)");
  s.bind(1, job.job.id).bind(2, std::string(protocol::to_string(job.job.state)));
  s.bind(3, static_cast<std::int64_t>(job.job.last_seq));
  if (job.idempotency_key.empty()) {
    s.bind_null(4);
  } else {
    s.bind(4, job.idempotency_key);
  }
  s.bind(5, job.fingerprint).bind(6, job.inputs.dump()).bind(7, nlohmann::json(job.job).dump());
  (void)s.step();
}

void SqliteJobStore::update(const protocol::Job& job) {
  const std::lock_guard lock(mutex_);
  Statement s(db_, "UPDATE jobs SET state = ?2, last_seq = ?3, doc = ?4 WHERE id = ?1");
  s.bind(1, job.id).bind(2, std::string(protocol::to_string(job.state)));
  s.bind(3, static_cast<std::int64_t>(job.last_seq)).bind(4, nlohmann::json(job).dump());
  (void)s.step();
  if (sqlite3_changes(db_) != 1) throw std::out_of_range("job store: no job '" + job.id + "'");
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
