#pragma once
// Jobs from submission to a finished job directory. The job store is the queue: a submission is a
// queued row, and a small pool of worker threads claims rows (JobStore::claim, held by a lease
// that a heartbeat thread renews) and calls pipeline::run_job. Several servers sharing a store
// take jobs from the one queue (docs/fleet.md). The I/O threads only submit and read; they never
// run a stage.

#include <atomic>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "easel/protocol/job.hpp"
#include "easel/protocol/node.hpp"
#include "easel/server/job_store.hpp"
#include "easel/server/options.hpp"
#include "eta.hpp"
#include "event_hub.hpp"
#include "metrics.hpp"
#include "samples.hpp"

namespace easel::server {

/// Why `arm` is not a kind of arm a job may ask for (model, sim, ur, grbl), or nullopt.
[[nodiscard]] std::optional<std::string> arm_request_problem(const std::string& arm);
/// Why `name` is not a node name (1-64 printable characters without spaces), or nullopt.
[[nodiscard]] std::optional<std::string> node_name_problem(const std::string& name);

/// Why a submission was refused; `status` is the HTTP status to answer with.
class SubmitError : public std::runtime_error {
 public:
  SubmitError(int status, std::string slug, const std::string& detail)
      : std::runtime_error(detail), status_(status), slug_(std::move(slug)) {}
  /// A refusal of one field: the 422's errors[{field, reason}].
  SubmitError(int status, std::string slug, const std::string& detail, std::string field,
              std::string reason)
      : std::runtime_error(detail),
        status_(status),
        slug_(std::move(slug)),
        field_(std::move(field)),
        reason_(std::move(reason)) {}
  [[nodiscard]] int status() const { return status_; }
  [[nodiscard]] const std::string& slug() const { return slug_; }
  [[nodiscard]] const std::string& field() const { return field_; }
  [[nodiscard]] const std::string& reason() const { return reason_; }

 private:
  int status_;
  std::string slug_;
  std::string field_;
  std::string reason_;
};

struct UploadFile {
  std::string name;  ///< form field: left, right, background_left, background_right, calibration
  std::string filename;  ///< stored as, e.g. left.png
  std::string_view bytes;
};

struct Submission {
  std::vector<UploadFile> files;
  /// The guidance box as parse_box clipped it ("x,y,width,height"); empty when none was given.
  std::string box;
  /// A rerun: the job whose finished stages this one may reuse (pipeline RunOptions::parent).
  std::string parent;
  nlohmann::json params = nlohmann::json::object();
  std::string idempotency_key;
  std::string fingerprint;
  /// The kind of arm the job asks for ("model", "sim", "ur", "grbl") and the server it asks for by
  /// name (ServerOptions::fleet.node); empty: any. Only a node that has them claims the job.
  std::string arm;
  std::string node;
  /// The stereo pair's size, which the stages check (Stage::check_image_size); 0 = not known.
  int width = 0;
  int height = 0;
};

struct SubmitResult {
  protocol::Job job;
  bool replayed = false;  ///< an earlier request with the same Idempotency-Key made this job
};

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
  // A job this node holds (runs), or one it finished recently.
  struct Live {
    protocol::Job job;
    std::shared_ptr<pipeline::JobControl> control = std::make_shared<pipeline::JobControl>();
    bool user_cancelled = false;
    bool unpersisted = false;  ///< the last write of this job to the store failed
    bool released = false;     ///< its run ended: the next write gives the job up in the store
    bool lost = false;  ///< its lease expired and another node took it: nothing more is written
    std::chrono::steady_clock::time_point started{};
    StageClock stage;                                 ///< for the ETA
    std::chrono::steady_clock::time_point claimed{};  ///< when this node took it
  };
  class Reporter;

  void worker_loop();
  /// Waits until a submission wakes the worker or the poll interval passes; false when stopping.
  bool wait_for_work();
  [[nodiscard]] bool stopping() const;
  /// Takes a claimed job into memory: true when it is to run now, false when it was settled
  /// instead (taken over while paused: held again; not resumable: interrupted; cancelled).
  bool adopt(Claim claim);
  /// Why a taken-over job must not run here (a real arm's canvas), or empty.
  [[nodiscard]] std::string not_resumable(const Claim& claim) const;
  void run_one(const std::string& id);
  void heartbeat_loop();
  /// Acts on a heartbeat asked for at `asked`: jobs whose leases were lost stop, requests of
  /// other nodes are done.
  void apply_renewal(const Renewal& renewal, std::chrono::steady_clock::time_point asked);
  /// The jobs this node ran before it started again: given up, and marked interrupted when they
  /// are not to resume.
  void recover_own_jobs();
  /// cancel/pause/resume of a job this node does not hold: changed in the store when nobody
  /// holds it, asked of its holder otherwise.
  JobActionOutcome act_in_store(const std::string& id, JobRequest what, protocol::Job& job);
  /// The job event of a change made in the store to a job nobody holds, and its last_seq.
  protocol::Job announce_unheld(const protocol::Job& job);
  /// Writes a job this node settled without running it and gives it up in the store.
  void settle(const std::string& id, const protocol::Job& job);
  [[nodiscard]] std::filesystem::path jobs_root() const;
  /// The job an earlier request with the same Idempotency-Key made (a different request with the
  /// key is refused), or nothing.
  [[nodiscard]] std::optional<SubmitResult> replay(const Submission& submission) const;
  /// A new job's id, when the server takes jobs and the queue has room; `key` (if any) marked in
  /// flight.
  [[nodiscard]] std::string reserve_id(const std::string& key);
  /// 422 naming `arm` or `node` when no registered node of the store could run the job.
  void check_fleet_request(const Submission& submission) const;
  /// The uploads written to the job directory, and the job's row (not yet inserted).
  StoredJob submission_row(const std::string& id, const Submission& submission);
  /// How run_one runs the stored job: resumed, with its parent's finished stages when it has one.
  [[nodiscard]] pipeline::RunOptions run_options(const StoredJob& stored,
                                                 pipeline::JobControl* control) const;
  /// The job's state from how its run ended (a shutdown's cancel queues it again), published.
  void finish_run(const std::string& id, const pipeline::JobControl& control,
                  const pipeline::JobResult& result);
  /// The job thread reached a checkpoint with a pause pending (paused) or left it (resumed).
  void checkpoint_reached(const std::string& id, bool paused);
  std::string new_id();
  /// Applies `change` to the in-memory job under the lock, then persists and returns a copy.
  /// `stage_clock` updates the job's StageClock under the same lock, before the ETA is estimated.
  template <class Change, class Clock>
  protocol::Job mutate(const std::string& id, Change&& change, bool persist, Clock&& stage_clock);
  template <class Change>
  protocol::Job mutate(const std::string& id, Change&& change, bool persist) {
    return mutate(id, std::forward<Change>(change), persist, [](StageClock&) {});
  }
  /// The job's state event; null (and logged) when the hub could not number it.
  FramePtr publish_job_event(const protocol::Job& job);
  void publish_state(const protocol::Job& job);
  /// Writes the job through; on failure (a full disk) logs, marks it unpersisted and goes on.
  void persist_or_keep(const protocol::Job& job);
  /// The job reached a terminal state and was persisted: it joins the most recently finished
  /// ones, and the oldest of those beyond the bound leave memory (the store still has them).
  void retire(const std::string& id);
  /// The stored view of a job that is not in memory (queued, run by another node, or finished
  /// long ago).
  [[nodiscard]] std::optional<protocol::Job> stored_job(const std::string& id) const;
  /// The paint stage began (`waiting`) or stopped waiting for a posted canvas photo; `seq` is the
  /// canvas event's (0: none was published).
  void canvas_wait_changed(const std::string& id, bool waiting, std::uint64_t seq);

  const ServerOptions& options_;
  JobStore& store_;
  EventHub& hub_;
  Metrics& metrics_;
  StageDurations stage_durations_;  ///< what the ETA expects of the stages still to come

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool work_posted_ = false;  ///< a submission or resume since a worker last looked
  // The jobs this node holds, and the most recently finished ones (finished_, oldest first);
  // every other job is only in the store.
  std::map<std::string, Live> jobs_;
  std::deque<std::string> finished_;
  std::set<std::string> submitting_keys_;
  FramePtr last_arm_;
  bool stopping_ = false;
  bool beating_ = false;  ///< the heartbeat runs (until the workers have stopped)
  std::condition_variable beat_wake_;
  std::mt19937_64 rng_;
  std::vector<std::thread> workers_;
  std::thread heartbeat_;
};

}  // namespace easel::server
