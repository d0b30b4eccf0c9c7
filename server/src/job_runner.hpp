#pragma once
// The workers: each claims a job from the store (FleetMembership), takes it in or settles it
// (JobRecords), runs it through pipeline::run_job with a JobReporter, and records how the run
// ended (the next state written and published, the job given up in the store).
//
// Lock discipline: mutex_ protects work_posted_ and stopping_ (the workers' wake-up) only; it is
// never held while the store is called or another lock is taken.

#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "easel/pipeline/job.hpp"
#include "easel/server/job_store.hpp"
#include "easel/server/options.hpp"
#include "eta.hpp"
#include "event_hub.hpp"
#include "fleet_membership.hpp"
#include "job_events.hpp"
#include "job_records.hpp"
#include "metrics.hpp"

namespace easel::server {

/// What the workers work with; every piece outlives them.
struct RunnerParts {
  JobStore& store;
  EventHub& hub;
  Metrics& metrics;
  StageDurations& stage_durations;
  JobRecords& records;
  JobEvents& events;
  FleetMembership& fleet;
};

class JobRunner {
 public:
  JobRunner(const ServerOptions& options, const RunnerParts& parts)
      : options_(options),
        store_(parts.store),
        hub_(parts.hub),
        metrics_(parts.metrics),
        stage_durations_(parts.stage_durations),
        records_(parts.records),
        events_(parts.events),
        fleet_(parts.fleet) {}
  ~JobRunner();
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  void start();
  /// Wakes the workers and joins them; a running job must have been asked to stop
  /// (JobRecords::close), so each finishes at its next checkpoint.
  void stop();
  /// A job was queued here: one idle worker looks now rather than at its next poll.
  void job_queued();
  /// A job held in the queue was resumed: every idle worker looks.
  void job_resumed();

 private:
  void worker_loop();
  /// Waits until a submission wakes the worker or the poll interval passes; false when stopping.
  bool wait_for_work();
  [[nodiscard]] bool stopping() const;
  /// Takes a claimed job into memory: true when it is to run now, false when it was settled
  /// instead (taken over while paused: held again; not resumable: interrupted; cancelled).
  bool adopt(Claim claim);
  /// Writes a job this node settled without running it and gives it up in the store.
  void settle(const std::string& id, const protocol::Job& job);
  void run_one(const std::string& id);
  /// How run_one runs the stored job: resumed, with its parent's finished stages when it has one.
  [[nodiscard]] pipeline::RunOptions run_options(const StoredJob& stored,
                                                 pipeline::JobControl* control) const;
  /// The job's state from how its run ended (a shutdown's cancel queues it again), published.
  void finish_run(const std::string& id, const pipeline::JobControl& control,
                  const pipeline::JobResult& result);

  const ServerOptions& options_;
  JobStore& store_;
  EventHub& hub_;
  Metrics& metrics_;
  StageDurations& stage_durations_;
  JobRecords& records_;
  JobEvents& events_;
  FleetMembership& fleet_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool work_posted_ = false;  ///< a submission or resume since a worker last looked
  bool stopping_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace easel::server
