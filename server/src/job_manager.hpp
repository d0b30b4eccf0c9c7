#pragma once
// Jobs from submission to a finished job directory: the facade the router uses. The job store is
// the queue: a submission is a queued row (JobAdmission), and a small pool of workers (JobRunner)
// claims rows (FleetMembership: a lease its heartbeat renews) and calls pipeline::run_job, whose
// callbacks a JobReporter turns into events and the job's record (JobRecords, JobEvents). Several
// servers sharing a store take jobs from the one queue (docs/fleet.md). The I/O threads only
// submit, read and ask; they never run a stage.
//
// Lock discipline: JobManager has no lock of its own. Each piece has its own mutex, protecting
// only its own members (their headers say which), and none is held while another is taken, the
// store is called or the hub publishes; JobRecords' is the only one under which a job's
// JobControl takes its lock.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "easel/protocol/job.hpp"
#include "easel/protocol/node.hpp"
#include "easel/server/job_store.hpp"
#include "easel/server/options.hpp"
#include "eta.hpp"
#include "event_hub.hpp"
#include "fleet_membership.hpp"
#include "job_admission.hpp"
#include "job_events.hpp"
#include "job_records.hpp"
#include "job_runner.hpp"
#include "metrics.hpp"
#include "samples.hpp"

namespace easel::server {

/// What a rerun of a job starts from: its uploaded files and what it was submitted with.
struct RerunSource {
  std::vector<SampleFile> files;  ///< stereo pair, empty scene, calibration, guidance pictures
  nlohmann::json params = nlohmann::json::object();
  std::string box;  ///< its guidance box, empty when none
};

/// What a cancel, pause or resume did. done: the job is now cancelled / paused / no longer paused
/// (pause and resume are idempotent: also when it already was); requested: a running job acts at
/// its next checkpoint.
enum class JobActionOutcome { done, requested, not_found, already_finished };

class JobManager {
 public:
  JobManager(const ServerOptions& options, JobStore& store, EventHub& hub, Metrics& metrics);
  ~JobManager();
  JobManager(const JobManager&) = delete;
  JobManager& operator=(const JobManager&) = delete;

  /// Registers this node in the store, gives up the jobs it held before a restart (they resume, or
  /// are marked interrupted), starts the workers and the heartbeat. Throws StoreError when the
  /// node's name is another live node's.
  void start();
  /// Refuses new jobs, asks running ones to stop at the next stage boundary (they are left queued
  /// and released, so they resume on the next start or on another node) and joins the workers.
  void stop();

  /// Throws SubmitError (429 queue full, 409 / 422 idempotency conflicts, 503 shutting down).
  SubmitResult submit(const Submission& submission);
  [[nodiscard]] std::optional<protocol::Job> get(const std::string& id) const;
  /// Newest first; `state` filters when given.
  [[nodiscard]] std::vector<protocol::Job> list(std::size_t limit,
                                                std::optional<protocol::JobState> state) const;
  JobActionOutcome cancel(const std::string& id, protocol::Job& job);
  /// A queued job is held in the queue (paused at once); a running one pauses at its next
  /// checkpoint (between stages, or where a stage calls StageContext::checkpoint()). A job that
  /// another node runs is asked through the store (requested). Likewise cancel and resume.
  JobActionOutcome pause(const std::string& id, protocol::Job& job);
  /// A job held in the queue becomes queued again; a paused running job goes on.
  JobActionOutcome resume(const std::string& id, protocol::Job& job);
  [[nodiscard]] std::filesystem::path work_dir(const std::string& id) const;
  /// What a rerun of job `id` starts from; nullopt when there is no such job. Throws SubmitError
  /// (409) when the job has not finished, or its uploads are gone.
  [[nodiscard]] std::optional<RerunSource> rerun_source(const std::string& id) const;
  [[nodiscard]] std::map<std::string, long> counts_by_state() const;
  /// Jobs waiting in the store's queue (of every node).
  [[nodiscard]] std::size_t queued() const;
  /// The servers registered in the store (GET /v1/nodes), this one marked.
  [[nodiscard]] protocol::NodeList nodes() const;
  /// This server's name among the nodes of its store.
  [[nodiscard]] const std::string& node() const { return options_.fleet.node; }
  /// The newest arm event of any job, as it went out on the stream (GET /v1/robot); null before
  /// the first one.
  [[nodiscard]] nlohmann::json last_arm_state() const;

 private:
  /// cancel/pause/resume of a job this node does not hold: changed in the store when nobody
  /// holds it, asked of its holder otherwise.
  JobActionOutcome act_in_store(const std::string& id, JobRequest what, protocol::Job& job);
  /// What another node asked of a job this node holds (at a heartbeat).
  void act_on_request(const std::string& id, JobRequest what);
  /// The stored view of a job that is not in memory (queued, run by another node, or finished
  /// long ago).
  [[nodiscard]] std::optional<protocol::Job> stored_job(const std::string& id) const;

  const ServerOptions& options_;
  JobStore& store_;
  StageDurations stage_durations_;  ///< what the ETA expects of the stages still to come
  JobRecords records_;
  JobEvents events_;
  JobAdmission admission_;
  FleetMembership fleet_;
  JobRunner runner_;
};

}  // namespace easel::server
