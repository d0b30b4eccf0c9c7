#pragma once
// The jobs this node holds (runs) and the most recently finished ones, in memory, and their
// writes to the store. Every other job is only in the store.
//
// Lock discipline: mutex_ protects jobs_, finished_ and closed_, and nothing else. No other lock
// of the server's is held while it is taken; under it only a job's JobControl takes its own (never
// the other way round). The store is never called with it held: a change is made under it and its
// copy written after.

#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "clock.hpp"
#include "easel/pipeline/job_control.hpp"
#include "easel/protocol/job.hpp"
#include "easel/server/job_store.hpp"
#include "easel/server/options.hpp"
#include "eta.hpp"

namespace easel::server {

/// Adds the names not listed yet to the job's artifacts.
void merge_artifacts(protocol::Job& job, const std::vector<std::string>& names);

/// What a cancel, pause or resume of a job held here did; not_held: this node does not run it
/// (the store decides), paused_at_checkpoint: a resume found it holding still, to be set running.
enum class HeldAction { not_held, finished, requested, done, paused_at_checkpoint };

/// How a run ended for its job's record: lost (another node took it over; forgotten here), asked
/// to stop by a user, or by this node's stop.
struct RunEnd {
  bool lost = false;
  bool user_cancelled = false;
  bool closing = false;
};

class JobRecords {
 public:
  JobRecords(const ServerOptions& options, JobStore& store, const StageDurations& durations)
      : options_(options), store_(store), durations_(durations) {}

  /// Takes a claimed job in (`job` as it is to be: running, or the state it is settled as).
  /// A running job taken in while the records are closed is asked to stop at once.
  void adopt(const protocol::Job& job);
  /// Lets jobs in again (JobManager::start) / asks every running one to stop at its next
  /// checkpoint and marks the records closed (JobManager::stop).
  void open();
  void close();
  [[nodiscard]] bool closed() const;

  [[nodiscard]] std::optional<protocol::Job> get(const std::string& id) const;
  /// The jobs whose view here is newer than the store's may be: unfinished, or not written.
  [[nodiscard]] std::map<std::string, protocol::Job> unsettled() const;
  [[nodiscard]] std::shared_ptr<pipeline::JobControl> control(const std::string& id) const;

  /// Applies `change` to the held job under the lock, then persists and returns a copy.
  /// `stage_clock` updates the job's StageClock under the same lock, before the ETA is estimated.
  template <class Change, class Clock>
  protocol::Job mutate(const std::string& id, Change&& change, bool persist, Clock&& stage_clock);
  template <class Change>
  protocol::Job mutate(const std::string& id, Change&& change, bool persist) {
    return mutate(id, std::forward<Change>(change), persist, [](StageClock&) {});
  }
  /// Writes the job through; on failure (a full disk) logs, marks it unpersisted and goes on. A
  /// job whose lease another node took is not written (and is asked to stop).
  void persist_or_keep(const protocol::Job& job);

  /// The job's run ended (or it was settled without one): its next write gives it up.
  void release(const std::string& id);
  /// How the run ended; a lost job is forgotten.
  [[nodiscard]] RunEnd end_run(const std::string& id);
  /// The job reached a terminal state and was persisted: it joins the most recently finished
  /// ones, and the oldest of those beyond the bound leave memory (the store still has them).
  void retire(const std::string& id);
  /// The job waits in the store again, nobody's.
  void forget(const std::string& id);

  // A user's request of a job this node holds; the outcome says what is left to do.
  [[nodiscard]] HeldAction cancel(const std::string& id, protocol::Job& job);
  [[nodiscard]] HeldAction pause(const std::string& id, protocol::Job& job);
  [[nodiscard]] HeldAction resume(const std::string& id, protocol::Job& job);

  /// After a heartbeat asked for at `asked`: the running jobs not `held` any more were taken over
  /// by another node; they are asked to stop and nothing more of them is written. Their ids.
  [[nodiscard]] std::vector<std::string> lose_unrenewed(
      const std::set<std::string>& held, std::chrono::steady_clock::time_point asked);

 private:
  struct Live {
    protocol::Job job;
    std::shared_ptr<pipeline::JobControl> control = std::make_shared<pipeline::JobControl>();
    bool user_cancelled = false;
    bool unpersisted = false;  ///< the last write of this job to the store failed
    bool released = false;     ///< its run ended: the next write gives the job up in the store
    bool lost = false;  ///< its lease expired and another node took it: nothing more is written
    StageClock stage;   ///< for the ETA
    std::chrono::steady_clock::time_point claimed{};  ///< when this node took it
  };

  const ServerOptions& options_;
  JobStore& store_;
  const StageDurations& durations_;  ///< what the ETA expects of the stages still to come

  mutable std::mutex mutex_;
  std::map<std::string, Live> jobs_;
  std::deque<std::string> finished_;  ///< the most recently finished, oldest first
  bool closed_ = false;
};

template <class Change, class Clock>
protocol::Job JobRecords::mutate(const std::string& id, Change&& change, bool persist,
                                 Clock&& stage_clock) {
  protocol::Job copy;
  {
    const std::lock_guard lock(mutex_);
    auto& live = jobs_.at(id);
    change(live.job);
    stage_clock(live.stage);
    live.job.updated = rfc3339_now();
    live.job.eta_seconds.reset();
    if (live.job.state == protocol::JobState::running) {
      live.job.eta_seconds = estimate_eta(live.stage, durations_, std::chrono::steady_clock::now());
    }
    copy = live.job;
  }
  if (persist) {
    persist_or_keep(copy);
  }
  return copy;
}

}  // namespace easel::server
