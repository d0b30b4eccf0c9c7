#pragma once
// The persistent list of jobs, behind one interface with two backends (docs/fleet.md):
//   - SQLite, the embedded default: one database file (WAL journal) under the data directory;
//   - PostgreSQL, for several servers sharing one store: `easel serve --store postgresql://…`.
// The artifacts themselves live in the job directories; a row holds what the API shows plus what
// a restart needs to run the job again.
//
//   auto where = parse_store_uri(options.store, options.data_dir);   // "" → <data_dir>/easel.db
//   std::unique_ptr<JobStore> store = open_job_store(where);

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "easel/protocol/job.hpp"

namespace easel::server {

struct StoredJob {
  protocol::Job job;
  std::string idempotency_key;  ///< empty when the client sent none
  std::string fingerprint;      ///< of the request body, to tell a replay from a key reuse
  nlohmann::json inputs = nlohmann::json::object();  ///< which uploads exist, and the params
};

/// A store URI that cannot be used (bad syntax, unknown scheme) or a store that cannot be opened
/// (file not creatable, server unreachable, schema too new). The message names the store as
/// StoreLocation::display does: never with its password.
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where the jobs are kept, from a store URI (parse_store_uri).
struct StoreLocation {
  enum class Kind { sqlite, postgresql };
  Kind kind = Kind::sqlite;
  std::filesystem::path file;  ///< sqlite: the database file
  std::string conninfo;        ///< postgresql: the URI as given, for libpq (it holds the password)
  std::string display;         ///< the URI without its password, for messages and logs
};

/// "" → `data_dir`/easel.db; "sqlite:PATH" or a plain path → that SQLite file;
/// "postgresql://…" or "postgres://…" (libpq's URI syntax) → PostgreSQL. Throws StoreError for
/// another scheme, an empty path, or a PostgreSQL URI libpq cannot parse.
[[nodiscard]] StoreLocation parse_store_uri(std::string_view uri,
                                            const std::filesystem::path& data_dir);

/// `uri` with the password (in the user information or a `password=` parameter) replaced by
/// "***", for messages.
[[nodiscard]] std::string redact_store_uri(std::string_view uri);

class JobStore {
 public:
  virtual ~JobStore() = default;
  JobStore() = default;
  JobStore(const JobStore&) = delete;
  JobStore& operator=(const JobStore&) = delete;

  /// Throws std::runtime_error when the id or the idempotency key exists already.
  virtual void insert(const StoredJob& job) = 0;
  /// Replaces the API view of an existing job. Throws std::out_of_range when it does not exist.
  virtual void update(const protocol::Job& job) = 0;

  [[nodiscard]] virtual std::optional<StoredJob> get(const std::string& id) const = 0;
  [[nodiscard]] virtual std::optional<StoredJob> find_by_idempotency_key(
      const std::string& key) const = 0;
  /// Oldest first (the order in which they were submitted).
  [[nodiscard]] virtual std::vector<StoredJob> all() const = 0;
  /// The jobs not in a terminal state, oldest first (what a starting server must look at).
  [[nodiscard]] virtual std::vector<StoredJob> unfinished() const = 0;
  /// Calls `visit` with jobs newest first until it returns false. With `state`, only the jobs
  /// stored in that state or in an unfinished one (whose stored state may lag behind the live
  /// one: the caller decides). `visit` runs under the store's lock: it must not call the store.
  virtual void visit_newest(std::optional<protocol::JobState> state,
                            const std::function<bool(const protocol::Job&)>& visit) const = 0;
  /// How many jobs are stored in each state (states without jobs are absent).
  [[nodiscard]] virtual std::map<std::string, long> count_by_state() const = 0;
  /// The largest last_seq of any job (so sequence numbers keep increasing across restarts).
  [[nodiscard]] virtual std::uint64_t max_seq() const = 0;
  /// The event sequence numbers handed out may reach `up_to` before the next reservation (the
  /// hub's high-water mark). Written through before the hub hands out a number above the last
  /// one, so a crash can never make a restarted server repeat a number. Never lowers it.
  virtual void reserve_seq(std::uint64_t up_to) = 0;
  /// The last reservation; 0 when none was made.
  [[nodiscard]] virtual std::uint64_t reserved_seq() const = 0;
  /// Taken by a server before it looks at the unfinished jobs, held while the store lives: until
  /// servers claim jobs one by one (docs/fleet.md), one server per store, or two would run the
  /// same job. Throws StoreError naming the store when another one holds it.
  virtual void lock_for_serving(std::string_view holder) = 0;
};

/// Opens the store, creating its tables or applying the schema migrations it lacks. Throws
/// StoreError naming `where.display` and the reason.
[[nodiscard]] std::unique_ptr<JobStore> open_job_store(const StoreLocation& where);

}  // namespace easel::server
