#pragma once
// The persistent list of jobs, behind one interface with two backends (docs/fleet.md):
//   - SQLite, the embedded default: one database file (WAL journal) under the data directory;
//   - PostgreSQL, for several servers sharing one store: `easel serve --store postgresql://…`.
// The artifacts themselves live in the job directories; a row holds what the API shows plus what
// a restart needs to run the job again.
//
//   auto where = parse_store_uri(options.store, options.data_dir);   // "" → <data_dir>/easel.db
//   std::unique_ptr<JobStore> store = open_job_store(where);

#include <chrono>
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

/// One server of the fleet sharing a store (docs/fleet.md), as it registers itself.
struct NodeRecord {
  std::string name;       ///< unique among the live nodes of the store (--node)
  std::string home;       ///< its data directory's identity: the same node after a restart
  std::string address;    ///< where its API answers (host:port), for people and the dashboard
  std::string arm;        ///< the arm's kind ("sim", "ur", "grbl"); empty: the 2D paint model
  std::string heartbeat;  ///< RFC 3339 (the store's clock) as read back; ignored when written
};

/// What another node asked of a job that this node holds: the holder acts on it (docs/fleet.md).
enum class JobRequest { cancel, pause, resume };
[[nodiscard]] const char* to_string(JobRequest r);
/// Throws std::invalid_argument for another text.
[[nodiscard]] JobRequest job_request_from_string(std::string_view s);

/// A job a node took from the store to run, and whom from: `taken_from` names the node whose
/// lease expired (it died or lost the store), empty when the job was waiting in the queue or its
/// holder released it at a stop.
struct Claim {
  StoredJob job;
  std::string taken_from;
  /// Asked of the job while its previous holder had it, and not acted on (JobStore::request).
  std::optional<JobRequest> request;
};

/// What renewing a node's leases found.
struct Renewal {
  /// The jobs it holds now: one it believes it runs and is not here was taken by another node
  /// after its lease expired.
  std::vector<std::string> held;
  std::vector<std::pair<std::string, JobRequest>> requests;  ///< asked of its jobs since the last
};

/// A job written by a node that does not hold it (its lease expired and another node took it),
/// or, for a write that needs the job unheld, held by a node.
class JobNotHeld : public std::runtime_error {
 public:
  JobNotHeld(const std::string& id, std::string holder)
      : std::runtime_error("job " + id +
                           (holder.empty() ? std::string(" is held by no node")
                                           : " is held by node '" + holder + "'")),
        holder_(std::move(holder)) {}
  [[nodiscard]] const std::string& holder() const { return holder_; }

 private:
  std::string holder_;
};

/// What JobStore::update does with the writer's hold on the job.
enum class Hold { keep, release };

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
  /// Replaces the API view of a job `node` holds (a job nobody holds when `node` is empty) and,
  /// with Hold::release, gives it up in the same write. Throws std::out_of_range when the job
  /// does not exist, JobNotHeld when another node holds it: a node whose lease expired writes
  /// nothing more of the job another node took over.
  virtual void update(const protocol::Job& job, std::string_view node = {},
                      Hold hold = Hold::keep) = 0;
  /// Under the row's lock: when no node holds job `id`, calls `change` with its stored view and
  /// writes it back if `change` returns true. Returns the view as stored after it, or throws
  /// JobNotHeld (without calling `change`) naming the holder; nullopt when there is no such job.
  /// How a node cancels, pauses or resumes a job no node runs, without racing a claim.
  virtual std::optional<protocol::Job> change_unheld(
      const std::string& id, const std::function<bool(protocol::Job&)>& change) = 0;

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
  /// How many queued jobs no node has claimed: the queue's depth as every node sees it. A claimed
  /// job stops waiting in the claim's own write, before its node shows it running.
  [[nodiscard]] virtual long count_waiting() const = 0;
  /// The largest last_seq of any job (so sequence numbers keep increasing across restarts).
  [[nodiscard]] virtual std::uint64_t max_seq() const = 0;
  /// The event sequence numbers handed out may reach `up_to` before the next reservation (the
  /// hub's high-water mark). Written through before the hub hands out a number above the last
  /// one, so a crash can never make a restarted server repeat a number. Never lowers it.
  virtual void reserve_seq(std::uint64_t up_to) = 0;
  /// The last reservation; 0 when none was made.
  [[nodiscard]] virtual std::uint64_t reserved_seq() const = 0;

  /// Registers the node, or renews a registration of the same `home`. Throws StoreError when a
  /// node of another home holds the name and its heartbeat is younger than `lease`.
  virtual void register_node(const NodeRecord& node, std::chrono::milliseconds lease) = 0;
  /// The registered nodes, by name.
  [[nodiscard]] virtual std::vector<NodeRecord> nodes() const = 0;
  /// Drops the holds `node` had before it started again (a restart after a crash or a stop):
  /// its jobs become claimable at once rather than when their leases run out. Returns them.
  virtual std::vector<StoredJob> release_held(std::string_view node) = 0;
  /// Takes the oldest claimable job for `node`, whose arm is of kind `arm` ("model", "sim", …),
  /// with a lease of `lease` (the store's clock); jobs asking for another arm kind or another
  /// node (Job::requested_arm, requested_node) are left to those. Claimable:
  /// a queued job nobody holds, a running or awaiting-canvas one nobody holds (its holder
  /// released it at a stop), or one whose holder's lease expired. Paused jobs nobody holds stay
  /// in the queue, held back. Each job is taken by one node even when several claim at once.
  virtual std::optional<Claim> claim(std::string_view node, std::string_view arm,
                                     std::chrono::milliseconds lease) = 0;
  /// The node's heartbeat: its registration and the leases of every job it holds extended to
  /// `lease` from now; returns what it lost, and what other nodes asked of its jobs.
  virtual Renewal renew(std::string_view node, std::chrono::milliseconds lease) = 0;
  /// Asks `holder`, which holds job `id`, to act (cancel, pause, resume) at its next heartbeat.
  /// false when `holder` no longer holds it (it finished or released it meanwhile).
  virtual bool request(const std::string& id, std::string_view holder, JobRequest what) = 0;

  /// Taken by a SQLite server before it looks at the unfinished jobs, held while the store lives:
  /// a SQLite store serves one server (its file is local). Throws StoreError naming the store
  /// when another one holds it. PostgreSQL stores serve a fleet: nothing to take.
  virtual void lock_for_serving(std::string_view holder) = 0;
};

/// Opens the store, creating its tables or applying the schema migrations it lacks. Throws
/// StoreError naming `where.display` and the reason.
[[nodiscard]] std::unique_ptr<JobStore> open_job_store(const StoreLocation& where);

}  // namespace easel::server
