#pragma once
// The embedded job store: one SQLite database file (WAL journal), by default the data
// directory's easel.db, one connection shared by the I/O and worker threads under a mutex.

#include <filesystem>
#include <mutex>
#include <optional>

#include "easel/core/folder_lock.hpp"
#include "easel/server/job_store.hpp"

struct sqlite3;

namespace easel::server {

class SqliteJobStore final : public JobStore {
 public:
  /// Opens or creates the database. Throws StoreError naming the file and SQLite's message.
  explicit SqliteJobStore(const std::filesystem::path& file);
  ~SqliteJobStore() override;

  void insert(const StoredJob& job) override;
  void update(const protocol::Job& job, std::string_view node, Hold hold) override;
  std::optional<protocol::Job> change_unheld(
      const std::string& id, const std::function<bool(protocol::Job&)>& change) override;
  [[nodiscard]] std::optional<StoredJob> get(const std::string& id) const override;
  [[nodiscard]] std::optional<StoredJob> find_by_idempotency_key(
      const std::string& key) const override;
  [[nodiscard]] std::vector<StoredJob> all() const override;
  [[nodiscard]] std::vector<StoredJob> unfinished() const override;
  void visit_newest(std::optional<protocol::JobState> state,
                    const std::function<bool(const protocol::Job&)>& visit) const override;
  [[nodiscard]] std::map<std::string, long> count_by_state() const override;
  [[nodiscard]] long count_waiting() const override;
  [[nodiscard]] std::uint64_t max_seq() const override;
  void reserve_seq(std::uint64_t up_to) override;
  [[nodiscard]] std::uint64_t reserved_seq() const override;
  void register_node(const NodeRecord& node, std::chrono::milliseconds lease) override;
  [[nodiscard]] std::vector<NodeRecord> nodes() const override;
  std::vector<StoredJob> release_held(std::string_view node) override;
  std::optional<Claim> claim(std::string_view node, std::string_view arm,
                             std::chrono::milliseconds lease) override;
  Renewal renew(std::string_view node, std::chrono::milliseconds lease) override;
  bool request(const std::string& id, std::string_view holder, JobRequest what) override;
  /// A lock file beside the database (<file>.lock): the data directory's own lock does not cover
  /// a database elsewhere (`--store sqlite:PATH`) that two data directories could name. Leases
  /// are kept on this process's clock, which is every holder's while the lock is held.
  void lock_for_serving(std::string_view holder) override;

 private:
  std::filesystem::path file_;
  mutable std::mutex mutex_;  // one connection, used by I/O and worker threads
  sqlite3* db_ = nullptr;
  std::optional<core::FolderLock> serving_;
};

}  // namespace easel::server
