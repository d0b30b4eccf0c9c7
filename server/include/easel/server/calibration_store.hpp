#pragma once
// Calibration records: a `calibrations` table in the server's SQLite database (easel.db, the job
// store's file), one row per calibration the server ran: its kind, when, a JSON summary of its
// quality figures, and the calibration file itself. Its own connection, so the job store's schema
// and locking are untouched; WAL and a busy timeout let the two connections share the file.

#include <cstdint>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

struct sqlite3;

namespace easel::server {

struct CalibrationRecord {
  std::int64_t id = 0;
  std::string kind;     ///< "stereo", "colour" or "canvas"
  std::string created;  ///< UTC, RFC 3339 ("2026-01-02T03:04:05Z")
  nlohmann::json summary = nlohmann::json::object();
  std::string file_name;  ///< e.g. "stereo.yml"
  std::string file;       ///< the calibration file's bytes (empty in list())
};

/// True for the kinds a record may have.
[[nodiscard]] bool is_calibration_kind(const std::string& kind);

class CalibrationStore {
 public:
  /// Opens or creates the database and the table. Throws std::runtime_error naming the file.
  explicit CalibrationStore(const std::filesystem::path& file);
  ~CalibrationStore();
  CalibrationStore(const CalibrationStore&) = delete;
  CalibrationStore& operator=(const CalibrationStore&) = delete;

  /// Stores a record (id and created are assigned) and returns it. Throws std::invalid_argument
  /// for an unknown kind.
  CalibrationRecord insert(const std::string& kind, const nlohmann::json& summary,
                           const std::string& file_name, const std::string& file);
  [[nodiscard]] std::optional<CalibrationRecord> get(std::int64_t id) const;
  /// Newest first, at most `limit`, without the files.
  [[nodiscard]] std::vector<CalibrationRecord> list(std::size_t limit = 100) const;
  /// The newest record of a kind, without its file.
  [[nodiscard]] std::optional<CalibrationRecord> latest(const std::string& kind) const;

 private:
  mutable std::mutex mutex_;
  sqlite3* db_ = nullptr;
};

}  // namespace easel::server
