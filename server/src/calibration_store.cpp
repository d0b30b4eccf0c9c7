#include "easel/server/calibration_store.hpp"

#include <sqlite3.h>

#include <stdexcept>

#include "clock.hpp"

namespace easel::server {
namespace {

std::runtime_error failure(sqlite3* db, const std::string& what) {
  return std::runtime_error("calibration store: " + what + ": " + sqlite3_errmsg(db));
}

class Query {
 public:
  Query(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK)
      throw failure(db, "cannot prepare a statement");
  }
  ~Query() { sqlite3_finalize(stmt_); }
  Query(const Query&) = delete;
  Query& operator=(const Query&) = delete;
  void text(int i, const std::string& s) {
    sqlite3_bind_text(stmt_, i, s.data(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
  }
  void blob(int i, const std::string& s) {
    sqlite3_bind_blob(stmt_, i, s.data(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
  }
  void integer(int i, std::int64_t v) { sqlite3_bind_int64(stmt_, i, v); }
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw failure(db_, "query failed");
  }
  [[nodiscard]] std::string column(int c) const {
    const auto* p = static_cast<const char*>(sqlite3_column_blob(stmt_, c));
    return p == nullptr ? std::string()
                        : std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, c)));
  }
  [[nodiscard]] std::int64_t column_int(int c) const { return sqlite3_column_int64(stmt_, c); }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

CalibrationRecord read_row(const Query& q, bool with_file) {
  CalibrationRecord r;
  r.id = q.column_int(0);
  r.kind = q.column(1);
  r.created = q.column(2);
  // Written by insert() from a json value; a row edited by hand into non-JSON shows as a string.
  r.summary = nlohmann::json::parse(q.column(3), nullptr, false);
  if (r.summary.is_discarded()) r.summary = q.column(3);
  r.file_name = q.column(4);
  if (with_file) r.file = q.column(5);
  return r;
}

}  // namespace

bool is_calibration_kind(const std::string& kind) {
  return kind == "stereo" || kind == "colour" || kind == "canvas";
}

CalibrationStore::CalibrationStore(const std::filesystem::path& file) {
  if (sqlite3_open_v2(file.c_str(), &db_,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    const std::string msg = db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw std::runtime_error("calibration store: cannot open " + file.string() + ": " + msg);
  }
  sqlite3_busy_timeout(db_, 5000);
  char* err = nullptr;
  const char* schema =
      "PRAGMA journal_mode=WAL;"
      "CREATE TABLE IF NOT EXISTS calibrations ("
      " id INTEGER PRIMARY KEY AUTOINCREMENT,"
      " kind TEXT NOT NULL CHECK (kind IN ('stereo', 'colour', 'canvas')),"
      " created TEXT NOT NULL,"
      " summary TEXT NOT NULL,"
      " file_name TEXT NOT NULL,"
      " file BLOB NOT NULL);"
      "CREATE INDEX IF NOT EXISTS calibrations_by_kind ON calibrations (kind, id);";
  if (sqlite3_exec(db_, schema, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err != nullptr ? err : "unknown error";
    sqlite3_free(err);
    sqlite3_close(db_);
    db_ = nullptr;
    throw std::runtime_error("calibration store: cannot create the table in " + file.string() +
                             ": " + msg);
  }
}

CalibrationStore::~CalibrationStore() {
  sqlite3_close(db_);
}

CalibrationRecord CalibrationStore::insert(const std::string& kind, const nlohmann::json& summary,
                                           const std::string& file_name, const std::string& file) {
  if (!is_calibration_kind(kind))
    throw std::invalid_argument("calibration kind: must be stereo, colour or canvas");
  CalibrationRecord r{0, kind, rfc3339_now(), summary, file_name, file};
  const std::lock_guard lock(mutex_);
  Query q(db_,
          "INSERT INTO calibrations (kind, created, summary, file_name, file) VALUES (?, ?, ?, ?, "
          "?)");
  q.text(1, kind);
  q.text(2, r.created);
  q.text(3, summary.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  q.text(4, file_name);
  q.blob(5, file);
  q.step();
  r.id = sqlite3_last_insert_rowid(db_);
  return r;
}

std::optional<CalibrationRecord> CalibrationStore::get(std::int64_t id) const {
  const std::lock_guard lock(mutex_);
  Query q(db_, "SELECT id, kind, created, summary, file_name, file FROM calibrations WHERE id = ?");
  q.integer(1, id);
  if (!q.step()) return std::nullopt;
  return read_row(q, true);
}

std::vector<CalibrationRecord> CalibrationStore::list(std::size_t limit) const {
  const std::lock_guard lock(mutex_);
  Query q(
      db_,
      "SELECT id, kind, created, summary, file_name FROM calibrations ORDER BY id DESC LIMIT ?");
  q.integer(1, static_cast<std::int64_t>(limit));
  std::vector<CalibrationRecord> out;
  while (q.step())
    out.push_back(read_row(q, false));
  return out;
}

std::optional<CalibrationRecord> CalibrationStore::latest(const std::string& kind) const {
  const std::lock_guard lock(mutex_);
  Query q(db_,
          "SELECT id, kind, created, summary, file_name FROM calibrations WHERE kind = ? ORDER BY "
          "id DESC LIMIT 1");
  q.text(1, kind);
  if (!q.step()) return std::nullopt;
  return read_row(q, false);
}

}  // namespace easel::server
