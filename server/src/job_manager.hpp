#pragma once
// Jobs from submission to a finished job directory: a bounded FIFO feeds a small pool of worker
// threads that call pipeline::run_job. The I/O threads only enqueue and read; they never run a
// stage.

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
#include "easel/server/job_store.hpp"
#include "easel/server/options.hpp"
#include "eta.hpp"
#include "event_hub.hpp"
#include "metrics.hpp"
#include "samples.hpp"

namespace easel::server {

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

  /// Loads the store, re-queues (or marks interrupted) unfinished jobs, starts the workers.
  void start();
  /// Refuses new jobs, asks running ones to stop at the next stage boundary (they are left queued,
  /// so they resume on the next start) and joins the workers.
  void stop();

  /// Throws SubmitError (429 queue full, 409 / 422 idempotency conflicts, 503 shutting down).
  SubmitResult submit(const Submission& submission);
  [[nodiscard]] std::optional<protocol::Job> get(const std::string& id) const;
  /// Newest first; `state` filters when given.
  [[nodiscard]] std::vector<protocol::Job> list(std::size_t limit,
                                                std::optional<protocol::JobState> state) const;
  JobActionOutcome cancel(const std::string& id, protocol::Job& job);
  /// A queued job is held in the queue (paused at once); a running one pauses at its next
  /// checkpoint (between stages, or where a stage calls StageContext::checkpoint()).
  JobActionOutcome pause(const std::string& id, protocol::Job& job);
  /// A job held in the queue becomes queued again; a paused running job goes on.
  JobActionOutcome resume(const std::string& id, protocol::Job& job);
  [[nodiscard]] std::filesystem::path work_dir(const std::string& id) const;
  /// What a rerun of job `id` starts from; nullopt when there is no such job. Throws SubmitError
  /// (409) when the job has not finished, or its uploads are gone.
  [[nodiscard]] std::optional<RerunSource> rerun_source(const std::string& id) const;
  [[nodiscard]] std::map<std::string, long> counts_by_state() const;
  [[nodiscard]] std::size_t queued() const;
  /// The newest arm event of any job, as it went out on the stream (GET /v1/robot); null before
  /// the first one.
  [[nodiscard]] nlohmann::json last_arm_state() const;

 private:
  struct Live {
    protocol::Job job;
    std::shared_ptr<pipeline::JobControl> control = std::make_shared<pipeline::JobControl>();
    bool user_cancelled = false;
    bool unpersisted = false;  ///< the last write of this job to the store failed
    std::chrono::steady_clock::time_point started{};
    StageClock stage;  ///< for the ETA
  };
  class Reporter;

  void worker_loop();
  void run_one(const std::string& id);
  /// The job an earlier request with the same Idempotency-Key made (a different request with the
  /// key is refused), or nothing.
  [[nodiscard]] std::optional<SubmitResult> replay(const Submission& submission) const;
  /// A new job's id, when the server takes jobs and the queue has room; `key` (if any) marked in
  /// flight.
  [[nodiscard]] std::string reserve_id(const std::string& key);
  /// The uploads written and the job's record inserted in the store.
  StoredJob store_submission(const std::string& id, const Submission& submission);
  /// How run_one runs the stored job: resumed, with its parent's finished stages when it has one.
  [[nodiscard]] pipeline::RunOptions run_options(const StoredJob& stored,
                                                 pipeline::JobControl* control) const;
  /// The job's state from how its run ended (a shutdown's cancel queues it again), published.
  void finish_run(const std::string& id, const pipeline::JobControl& control,
                  const pipeline::JobResult& result);
  /// The job thread reached a checkpoint with a pause pending (paused) or left it (resumed).
  void checkpoint_reached(const std::string& id, bool paused);
  /// The first queued job that is not held by a pause; queue_.end() when none. Under mutex_.
  std::deque<std::string>::iterator next_runnable();
  std::string new_id();
  /// Applies `change` to the in-memory job under the lock, then persists and returns a copy.
  /// `stage_clock` updates the job's StageClock under the same lock, before the ETA is estimated.
  template <class Change, class Clock>
  protocol::Job mutate(const std::string& id, Change&& change, bool persist, Clock&& stage_clock);
  template <class Change>
  protocol::Job mutate(const std::string& id, Change&& change, bool persist) {
    return mutate(id, std::forward<Change>(change), persist, [](StageClock&) {});
  }
  void publish_state(const protocol::Job& job);
  /// Writes the job through; on failure (a full disk) logs, marks it unpersisted and goes on.
  void persist_or_keep(const protocol::Job& job);
  /// The job reached a terminal state and was persisted: it joins the most recently finished
  /// ones, and the oldest of those beyond the bound leave memory (the store still has them).
  void retire(const std::string& id);
  /// The stored view of a job that is not in memory (finished long ago, or not yet inserted).
  [[nodiscard]] std::optional<protocol::Job> stored_job(const std::string& id) const;
  /// pause()/resume() of a job not in memory: finished (already_finished, `job` set) or unknown.
  JobActionOutcome evicted_outcome(const std::string& id, protocol::Job& job) const;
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
  // Unfinished jobs, and the most recently finished ones (finished_, oldest first); every other
  // job is only in the store.
  std::map<std::string, Live> jobs_;
  std::deque<std::string> finished_;
  std::deque<std::string> queue_;
  std::set<std::string> submitting_keys_;
  FramePtr last_arm_;
  bool stopping_ = false;
  std::mt19937_64 rng_;
  std::vector<std::thread> workers_;
};

}  // namespace easel::server
