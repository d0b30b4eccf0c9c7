#pragma once
// This server as a node of its store's fleet (docs/fleet.md): its registration, the claims its
// workers make on queued jobs, the rules for a job taken over from another node, and the
// heartbeat that renews its leases and brings it the requests other nodes left for its jobs.
//
// Lock discipline: mutex_ protects beating_ (and wakes the heartbeat) only; it is never held
// while the store is called or another lock is taken.

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "easel/protocol/job.hpp"
#include "easel/server/job_store.hpp"
#include "easel/server/options.hpp"
#include "job_events.hpp"
#include "job_records.hpp"

namespace easel::server {

/// What a node's arm (NodeRecord::arm, empty for the 2D model) is called in a job's request.
[[nodiscard]] std::string arm_kind(const std::string& arm);

/// What a claimed job becomes instead of running here, when it does not run: the state it is
/// settled as, and why.
struct Settlement {
  protocol::JobState state = protocol::JobState::queued;
  std::string why;
};

class FleetMembership {
 public:
  /// A request another node left for a job this node holds (cancel, pause or resume).
  using RequestHandler = std::function<void(const std::string& id, JobRequest what)>;

  FleetMembership(const ServerOptions& options, JobStore& store, JobRecords& records,
                  JobEvents& events)
      : options_(options), store_(store), records_(records), events_(events) {}
  ~FleetMembership() { stop_heartbeat(); }
  FleetMembership(const FleetMembership&) = delete;
  FleetMembership& operator=(const FleetMembership&) = delete;

  /// Registers this node (StoreError when the name is another live node's) and gives up the jobs
  /// it held before a restart: they resume, or are marked interrupted (--no-resume).
  void join();
  void start_heartbeat(RequestHandler on_request);
  /// After the last run has released its job: the leases are renewed until then.
  void stop_heartbeat();

  /// The oldest job this node may run, claimed with a lease; nullopt when there is none or the
  /// store is unreachable (said once per worker: `last_error` is that worker's).
  [[nodiscard]] std::optional<Claim> claim(std::string& last_error);
  /// A claimed job that must not run here: cancelled or paused while its node had it, or (taken
  /// over mid-run) not to be resumed; nullopt when it runs.
  [[nodiscard]] std::optional<Settlement> settlement(const Claim& claim, bool ran_before) const;

  [[nodiscard]] const std::string& node() const { return options_.fleet.node; }

 private:
  /// Why a taken-over job must not run here (a real arm's canvas), or empty.
  [[nodiscard]] std::string not_resumable(const Claim& claim) const;
  void recover_own_jobs();
  void heartbeat_loop();
  /// Acts on a heartbeat asked for at `asked`: jobs whose leases were lost stop, requests of
  /// other nodes are done.
  void apply_renewal(const Renewal& renewal, std::chrono::steady_clock::time_point asked);
  [[nodiscard]] std::string own_arm() const;

  const ServerOptions& options_;
  JobStore& store_;
  JobRecords& records_;
  JobEvents& events_;
  RequestHandler on_request_;

  std::mutex mutex_;
  std::condition_variable beat_wake_;
  bool beating_ = false;
  std::thread heartbeat_;
};

}  // namespace easel::server
