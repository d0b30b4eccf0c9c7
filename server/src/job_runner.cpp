#include "job_runner.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include "easel/pipeline/job.hpp"
#include "easel/pipeline/job_directory.hpp"
#include "job_folders.hpp"
#include "job_reporter.hpp"

namespace easel::server {
namespace {

using protocol::JobState;

// The job's inputs from its stored record: the uploads it lists, its params and guidance.
pipeline::JobInputs job_inputs(const StoredJob& stored, const std::filesystem::path& uploads) {
  const nlohmann::json& spec = stored.inputs;
  auto file = [&](const char* name) -> std::optional<std::filesystem::path> {
    if (!spec.contains(name)) {
      return std::nullopt;
    }
    return uploads / spec.at(name).get<std::string>();
  };
  pipeline::JobInputs inputs;
  for (const char* required : {"left", "right"}) {
    if (!spec.contains(required)) {
      throw std::runtime_error(std::string("the job's record lists no ") + required + " image");
    }
  }
  inputs.left = *file("left");
  inputs.right = *file("right");
  inputs.background_left = file("background_left");
  inputs.background_right = file("background_right");
  inputs.calibration = file("calibration");
  inputs.params = spec.value("params", nlohmann::json::object());
  inputs.guidance.scribbles = file("scribbles");
  inputs.guidance.trimap = file("trimap");
  inputs.guidance.mask = file("mask");
  if (spec.contains("box")) {
    inputs.guidance.box = spec.at("box").get<std::string>();
  }
  return inputs;
}

// Per thread on Linux: only this worker (and threads it starts) runs at the lower priority.
void lower_this_threads_priority(int nice) {
  if (nice == 0) {
    return;
  }
  const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
  const int current = ::getpriority(PRIO_PROCESS, tid);
  (void)::setpriority(PRIO_PROCESS, tid, std::clamp(current + nice, -20, 19));
}

}  // namespace

JobRunner::~JobRunner() {
  stop();
}

void JobRunner::start() {
  {
    const std::lock_guard lock(mutex_);
    stopping_ = false;
  }
  // One arm paints one job at a time.
  const int workers = options_.arm ? 1 : std::max(1, options_.jobs.workers);
  for (int i = 0; i < workers; ++i) {
    workers_.emplace_back([this] { worker_loop(); });
  }
}

void JobRunner::stop() {
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (auto& w : workers_) {
    if (w.joinable()) {
      w.join();
    }
  }
  workers_.clear();
}

void JobRunner::job_queued() {
  {
    const std::lock_guard lock(mutex_);
    work_posted_ = true;
  }
  wake_.notify_one();
}

void JobRunner::job_resumed() {
  {
    const std::lock_guard lock(mutex_);
    work_posted_ = true;
  }
  wake_.notify_all();
}

void JobRunner::worker_loop() {
  lower_this_threads_priority(options_.jobs.worker_nice);
  std::string last_error;
  bool look_again = false;  // a job just ended: the queue may hold more at once
  while (look_again ? !stopping() : wait_for_work()) {
    look_again = false;
    std::optional<Claim> claim = fleet_.claim(last_error);
    if (!claim) {
      continue;
    }
    look_again = true;
    const std::string id = claim->job.job.id;
    if (adopt(std::move(*claim))) {
      run_one(id);
    }
  }
}

bool JobRunner::stopping() const {
  const std::lock_guard lock(mutex_);
  return stopping_;
}

bool JobRunner::wait_for_work() {
  std::unique_lock lock(mutex_);
  wake_.wait_for(lock, options_.fleet.poll, [this] { return stopping_ || work_posted_; });
  work_posted_ = false;
  return !stopping_;
}

bool JobRunner::adopt(Claim claim) {
  const bool ran_before = !claim.job.job.node.empty() || claim.job.job.state != JobState::queued;
  // Judged on the claim as it came, before its job is moved out of it (a moved-from stage would
  // never read "paint").
  const auto settlement = fleet_.settlement(claim, ran_before);
  protocol::Job job = std::move(claim.job.job);
  const std::string id = job.id;
  // A kill between a stage's manifest write and the store's record of that stage leaves finished
  // artifacts out of the stored list; the manifest is the authority.
  if (ran_before) {
    merge_artifacts(job, pipeline::finished_artifacts(work_dir(options_, id)));
  }
  job.node = fleet_.node();
  job.state = settlement ? settlement->state : JobState::running;
  if (settlement) {
    job.error = settlement->why;
  }
  records_.adopt(job);
  if (settlement) {
    settle(id, job);
    return false;
  }
  // The operator's record of who ran what (a fleet's logs together say it once per run).
  std::fprintf(
      stderr, "easel: job %s: running on node %s%s\n", id.c_str(), fleet_.node().c_str(),
      claim.taken_from.empty() ? "" : (", taken over from node " + claim.taken_from).c_str());
  if (ran_before) {
    const std::string from =
        claim.taken_from.empty()
            ? std::string("queued again after a server restart")
            : "taken over from node '" + claim.taken_from + "', whose lease expired";
    hub_.publish(id, protocol::LogEventData{"info", from + "; it resumes after its last "
                                                           "finished stage"});
  }
  return true;
}

void JobRunner::settle(const std::string& id, const protocol::Job& job) {
  if (job.state == JobState::paused) {
    hub_.publish(id, protocol::LogEventData{"info",
                                            "paused when its server stopped; it stays paused "
                                            "until resumed"});
  }
  records_.persist_or_keep(job);  // stored before anyone hears of it
  records_.release(id);           // the event's write gives the job up
  events_.publish_state(job);
  if (protocol::is_terminal(job.state)) {
    records_.retire(id);
    return;
  }
  records_.forget(id);  // waiting in the store again, nobody's
}

pipeline::RunOptions JobRunner::run_options(const StoredJob& stored,
                                            pipeline::JobControl* control) const {
  pipeline::RunOptions run;
  run.resume = true;
  run.limits = options_.jobs.inputs;
  run.control = control;
  run.arm = options_.arm;
  if (stored.inputs.contains("parent")) {
    // The parent's finished stages are reused while its work folder lasts; without it the
    // rerun runs every stage.
    const std::string parent_id = stored.inputs.at("parent").get<std::string>();
    const auto parent = work_dir(options_, parent_id);
    if (std::filesystem::exists(parent / "manifest.json")) {
      run.parent = parent;
      run.parent_id = parent_id;
    }
  }
  return run;
}

void JobRunner::run_one(const std::string& id) {
  const std::shared_ptr<pipeline::JobControl> control = records_.control(id);
  events_.publish_state(records_.mutate(
      id, [](protocol::Job& j) { j.error.clear(); }, true));
  pipeline::JobResult result;
  try {
    const auto stored = store_.get(id);
    if (!stored) {
      throw std::runtime_error("the job's record is missing from the job store");
    }
    const auto inputs = job_inputs(*stored, uploads_dir(options_, id));
    JobReporter reporter(
        {records_, events_, hub_, metrics_, stage_durations_, options_.jobs.snapshot_interval}, id);
    auto stages = options_.stages();
    result = pipeline::run_job(inputs, stages, work_dir(options_, id), reporter,
                               run_options(*stored, control.get()));
  } catch (const std::exception& e) {
    result.outcome = pipeline::JobOutcome::failed;
    result.error = e.what();
  }
  finish_run(id, *control, result);
}

void JobRunner::finish_run(const std::string& id, const pipeline::JobControl& control,
                           const pipeline::JobResult& result) {
  JobState final_state = result.succeeded()                                  ? JobState::succeeded
                         : result.outcome == pipeline::JobOutcome::cancelled ? JobState::cancelled
                                                                             : JobState::failed;
  std::string error = result.succeeded() ? std::string() : result.error;
  // Another node has the job now: this one forgets it without a word to the store.
  const RunEnd end = records_.end_run(id);
  if (end.lost) {
    return;
  }
  if (final_state == JobState::cancelled && !end.user_cancelled && end.closing) {
    // Stopped by shutdown at a checkpoint: the job directory holds every finished stage, and
    // the next start resumes it (a paused job stays paused). Not a user-visible failure.
    final_state = control.paused() ? JobState::paused : JobState::queued;
    error.clear();
  }
  const auto job = records_.mutate(
      id,
      [&](protocol::Job& j) {
        j.state = final_state;
        j.error = error;
        j.alarm = result.alarm;
        j.nothing_painted = result.succeeded() ? result.nothing_painted : std::string();
        merge_artifacts(j, result.unfinished_artifacts);  // a cancelled job keeps its canvas so far
        if (final_state == JobState::succeeded) {
          j.progress = 1.0;
        }
      },
      true);             // stored before anyone hears of it: a client listing on the event finds it
  records_.release(id);  // the event's write gives the job up
  if (protocol::is_terminal(final_state)) {
    hub_.forget_latest(id);
  }
  events_.publish_state(job);
  if (protocol::is_terminal(final_state)) {
    records_.retire(id);
    return;
  }
  // Queued again by a stop: it waits in the store for this node's next start, or another node.
  records_.forget(id);
}

}  // namespace easel::server
