#pragma once
// The shared job store: a PostgreSQL database (libpq), its schema made and upgraded by
// pg::migrate at open. One connection shared by the I/O and worker threads under a mutex, as the
// SQLite store does; a lost connection is made again by the next call.

#include <mutex>
#include <string>

#include "easel/server/job_store.hpp"
#include "pg_connection.hpp"

namespace easel::server {

class PostgresJobStore final : public JobStore {
 public:
  /// Connects to `conninfo` (a postgresql:// URI) and applies the migrations the database lacks.
  /// Throws StoreError naming `display` (the URI without its password).
  PostgresJobStore(const std::string& conninfo, const std::string& display);

  void insert(const StoredJob& job) override;
  void update(const protocol::Job& job, std::string_view node, Hold hold) override;
  std::optional<protocol::Job> change_unheld(
      const std::string& id, const std::function<bool(protocol::Job&)>& change) override;
  [[nodiscard]] std::optional<StoredJob> get(const std::string& id) const override;
  [[nodiscard]] std::optional<StoredJob> find_by_idempotency_key(
      const std::string& key) const override;
  [[nodiscard]] std::vector<StoredJob> all() const override;
  [[nodiscard]] std::vector<StoredJob> unfinished() const override;
  /// Reads a page of jobs at a time, so a long history is never all in memory at once.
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
  /// Nothing: servers sharing the database claim its jobs one by one.
  void lock_for_serving(std::string_view holder) override;

  /// The schema version after open (pg::migrations().size()).
  [[nodiscard]] int schema_version() const { return schema_version_; }

 private:
  mutable std::mutex mutex_;
  mutable pg::Connection c_;
  int schema_version_ = 0;
};

}  // namespace easel::server
