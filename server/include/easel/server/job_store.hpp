#pragma once
// The persistent list of jobs: one SQLite database file (WAL journal) under the data directory. The
// artifacts themselves live in the job directories; a row holds what the API shows plus what a
// restart needs to run the job again.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "easel/protocol/job.hpp"

struct sqlite3;

namespace easel::server {

struct StoredJob {
  protocol::Job job;
  std::string idempotency_key;  ///< empty when the client sent none
  std::string fingerprint;      ///< of the request body, to tell a replay from a key reuse
  nlohmann::json inputs = nlohmann::json::object();  ///< which uploads exist, and the params
};

class JobStore {
 public:
  /// Opens or creates the database. Throws std::runtime_error naming the file and SQLite's message.
  explicit JobStore(const std::filesystem::path& file);
  ~JobStore();
  JobStore(const JobStore&) = delete;
  JobStore& operator=(const JobStore&) = delete;

  /// Throws std::runtime_error when the id or the idempotency key exists already.
  void insert(const StoredJob& job);
  /// Replaces the API view of an existing job. Throws std::out_of_range when it does not exist.
  void update(const protocol::Job& job);

  [[nodiscard]] std::optional<StoredJob> get(const std::string& id) const;
  [[nodiscard]] std::optional<StoredJob> find_by_idempotency_key(const std::string& key) const;
  /// Oldest first (the order in which they were submitted).
  [[nodiscard]] std::vector<StoredJob> all() const;
  /// The jobs not in a terminal state, oldest first (what a starting server must look at).
  [[nodiscard]] std::vector<StoredJob> unfinished() const;
  /// Calls `visit` with jobs newest first until it returns false. With `state`, only the jobs
  /// stored in that state or in an unfinished one (whose stored state may lag behind the live
  /// one: the caller decides). `visit` runs under the store's lock: it must not call the store.
  void visit_newest(std::optional<protocol::JobState> state,
                    const std::function<bool(const protocol::Job&)>& visit) const;
  /// How many jobs are stored in each state (states without jobs are absent).
  [[nodiscard]] std::map<std::string, long> count_by_state() const;
  /// The largest last_seq of any job (so sequence numbers keep increasing across restarts).
  [[nodiscard]] std::uint64_t max_seq() const;
  /// The event sequence numbers handed out may reach `up_to` before the next reservation (the
  /// hub's high-water mark). Written through before the hub hands out a number above the last
  /// one, so a crash can never make a restarted server repeat a number.
  void reserve_seq(std::uint64_t up_to);
  /// The last reservation; 0 when none was made.
  [[nodiscard]] std::uint64_t reserved_seq() const;

 private:
  mutable std::mutex mutex_;  // one connection, used by I/O and worker threads
  sqlite3* db_ = nullptr;
};

}  // namespace easel::server
