#include "job_manager.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>

#include "clock.hpp"
#include "easel/pipeline/admission.hpp"
#include "easel/pipeline/errors.hpp"
#include "easel/pipeline/job.hpp"
#include "easel/pipeline/job_directory.hpp"

namespace easel::server {
namespace {

using protocol::JobState;

// The same checks run_job makes, done at submission so a bad parameter is a 422, not a failed job.
// The job's parameters resolved as run_job will resolve them, and checked against the stereo
// pair's size, before the job is queued.
void validate_params(const StageFactory& factory, const Submission& submission) {
  auto stages = factory();
  (void)pipeline::configure_stages(stages, submission.params);
  if (submission.width > 0) pipeline::check_image_size(stages, submission.width, submission.height);
}

void merge_artifacts(protocol::Job& job, const std::vector<std::string>& names) {
  for (const auto& name : names) {
    if (std::find(job.artifacts.begin(), job.artifacts.end(), name) == job.artifacts.end())
      job.artifacts.push_back(name);
  }
}

}  // namespace

// Turns the pipeline's callbacks (on the worker thread) into job state and hub events.
class JobManager::Reporter final : public pipeline::Observer {
 public:
  Reporter(JobManager& m, std::string id) : m_(m), id_(std::move(id)) {}

  void on_stage(const pipeline::StageEvent& e) override {
    const bool finished =
        e.status == pipeline::StageStatus::succeeded || e.status == pipeline::StageStatus::skipped;
    index_ = e.index;
    count_ = std::max(1, e.count);
    // Listed before the event goes out: a client fetches an artifact as soon as it hears of it, and
    // the artifacts route serves only what the job lists.
    if (!e.artifacts.empty()) {
      m_.mutate(
          id_, [&](protocol::Job& j) { merge_artifacts(j, e.artifacts); }, false);
    }
    auto frame = m_.hub_.publish(
        id_, protocol::StageEventData{e.stage, e.index, e.count, pipeline::to_string(e.status),
                                      e.ms, e.artifacts, e.message});
    if (e.status == pipeline::StageStatus::succeeded) {
      m_.metrics_.observe_stage(e.stage, e.ms / 1000.0);
      m_.stage_durations_.record(e.index, e.stage, e.ms / 1000.0);
    }
    m_.mutate(
        id_,
        [&](protocol::Job& j) {
          j.stage = e.stage;
          j.stage_index = e.index;
          j.stage_count = e.count;
          j.progress = (e.index + (finished ? 1.0 : 0.0)) / count_;
          merge_artifacts(j, e.artifacts);
          j.last_seq = frame->seq;
        },
        true,
        [&](StageClock& clock) {
          if (e.status == pipeline::StageStatus::running) {
            clock = {e.index, e.stage, std::chrono::steady_clock::now(), 0.0, std::nullopt};
          } else if (finished) {
            clock.fraction = 1.0;
          }
        });
    if (e.status == pipeline::StageStatus::failed && e.detail != e.message) {
      // The job's clients read e.message; the library's source locations are for the operator.
      std::fprintf(stderr, "easel: job %s: stage %s failed: %s\n", id_.c_str(), e.stage.c_str(),
                   e.detail.c_str());
    }
  }

  void on_progress(const std::string& stage, double fraction, const std::string& message) override {
    fraction = std::clamp(fraction, 0.0, 1.0);
    const double job_progress = (index_ + fraction) / count_;
    auto frame =
        m_.hub_.publish(id_, protocol::ProgressEventData{stage, fraction, job_progress, message});
    m_.mutate(
        id_,
        [&](protocol::Job& j) {
          j.progress = job_progress;
          j.last_seq = frame->seq;
        },
        false,
        [&](StageClock& clock) {
          clock.fraction = fraction;
          clock.reported = std::chrono::steady_clock::now();
        });
  }

  void on_snapshot(const std::string& stage, const cv::Mat& bgr) override {
    const auto now = std::chrono::steady_clock::now();
    if (bgr.empty() || now - last_snapshot_ < m_.options_.jobs.snapshot_interval) return;
    last_snapshot_ = now;
    std::vector<unsigned char> png;
    // Fast compression: the live view values latency over bytes.
    if (!cv::imencode(".png", bgr, png, {cv::IMWRITE_PNG_COMPRESSION, 1})) return;
    auto frame = m_.hub_.publish_snapshot(id_, stage, std::string(png.begin(), png.end()), bgr.cols,
                                          bgr.rows);
    m_.mutate(
        id_, [&](protocol::Job& j) { j.last_seq = frame->seq; }, false);
  }

  void on_log(pipeline::LogLevel level, const std::string& message) override {
    auto frame = m_.hub_.publish(id_, protocol::LogEventData{pipeline::to_string(level), message});
    m_.mutate(
        id_, [&](protocol::Job& j) { j.last_seq = frame->seq; }, false);
  }

  void on_pause(const std::string& /*stage*/, bool paused) override {
    m_.checkpoint_reached(id_, paused);
  }

  void on_canvas_requested(const std::string& /*stage*/,
                           const pipeline::CanvasRequest& r) override {
    const std::string message = "post a photo of the canvas to POST /v1/jobs/" + id_ +
                                "/canvas; markers 0-3 must be visible (" + r.message + ")";
    auto frame =
        m_.hub_.publish(id_, protocol::CanvasRequestedEventData{r.round, message, r.timeout_s});
    m_.canvas_wait_changed(id_, true, frame->seq);
    on_log(pipeline::LogLevel::info, message);
  }

  void on_canvas_received(const std::string& /*stage*/,
                          const pipeline::CanvasReceipt* receipt) override {
    std::uint64_t seq = 0;
    if (receipt != nullptr) {
      seq = m_.hub_
                .publish(id_, protocol::CanvasReceivedEventData{receipt->round, receipt->width,
                                                                receipt->height,
                                                                receipt->reprojection_rms_px})
                ->seq;
    }
    m_.canvas_wait_changed(id_, false, seq);
  }

  // Already thinned to <= 10 Hz by the paint stage (latest wins there too): limiting again here
  // could drop the last sample of a quiet spell (the arm paused, a round finished).
  void on_arm_state(const std::string& /*stage*/, const pipeline::ArmStateEvent& e) override {
    auto frame = m_.hub_.publish_arm(
        id_, protocol::ArmEventData{e.state, e.stroke, e.strokes_done, e.strokes_total,
                                    e.joints_rad, e.tool_mm, e.tool_rotation, e.force_n});
    {
      const std::lock_guard lock(m_.mutex_);
      m_.last_arm_ = frame;
    }
    m_.mutate(
        id_, [&](protocol::Job& j) { j.last_seq = frame->seq; }, false);
  }

 private:
  JobManager& m_;
  std::string id_;
  int index_ = 0;
  int count_ = 1;
  std::chrono::steady_clock::time_point last_snapshot_{};
};

JobManager::JobManager(const ServerOptions& options, JobStore& store, EventHub& hub,
                       Metrics& metrics)
    : options_(options),
      store_(store),
      hub_(hub),
      metrics_(metrics),
      rng_(std::random_device{}()) {}

JobManager::~JobManager() {
  stop();
}

template <class Change, class Clock>
protocol::Job JobManager::mutate(const std::string& id, Change&& change, bool persist,
                                 Clock&& stage_clock) {
  protocol::Job copy;
  {
    const std::lock_guard lock(mutex_);
    auto& live = jobs_.at(id);
    change(live.job);
    stage_clock(live.stage);
    live.job.updated = rfc3339_now();
    live.job.eta_seconds.reset();
    if (live.job.state == JobState::running) {
      live.job.eta_seconds =
          estimate_eta(live.stage, stage_durations_, std::chrono::steady_clock::now());
    }
    copy = live.job;
  }
  if (persist) persist_or_keep(copy);
  return copy;
}

void JobManager::persist_or_keep(const protocol::Job& job) {
  bool ok = true;
  try {
    store_.update(job);
  } catch (const std::exception& e) {
    // A full disk must not take the server down (this runs on worker threads): the job goes on
    // in memory, and stays there until a later write of it succeeds.
    ok = false;
    std::fprintf(stderr, "easel: job %s: state not persisted: %s\n", job.id.c_str(), e.what());
  }
  const std::lock_guard lock(mutex_);
  const auto it = jobs_.find(job.id);
  if (it != jobs_.end()) it->second.unpersisted = !ok;
}

void JobManager::canvas_wait_changed(const std::string& id, bool waiting, std::uint64_t seq) {
  bool changed = false;
  const auto job = mutate(
      id,
      [&](protocol::Job& j) {
        if (seq != 0) j.last_seq = seq;
        if (waiting && j.state == JobState::running) {
          j.state = JobState::awaiting_canvas;
          changed = true;
        } else if (!waiting && j.state == JobState::awaiting_canvas) {
          j.state = JobState::running;
          changed = true;
        }
      },
      true);
  if (changed) publish_state(job);
}

void JobManager::publish_state(const protocol::Job& job) {
  FramePtr frame;
  try {
    frame = hub_.publish(
        job.id, protocol::JobEventData{job.state, job.error, job.alarm, job.nothing_painted});
  } catch (const std::exception& e) {
    // The hub could not reserve sequence numbers in the store: no event goes out (watchers
    // read the state over HTTP), the state change itself stands.
    std::fprintf(stderr, "easel: job %s: state event not sent: %s\n", job.id.c_str(), e.what());
    persist_or_keep(job);
    return;
  }
  mutate(
      job.id, [&](protocol::Job& j) { j.last_seq = frame->seq; }, true);
}

std::filesystem::path JobManager::work_dir(const std::string& id) const {
  return options_.data_dir / "jobs" / id / "work";
}

std::optional<RerunSource> JobManager::rerun_source(const std::string& id) const {
  const auto job = get(id);
  if (!job) return std::nullopt;
  if (!protocol::is_terminal(job->state)) {
    throw SubmitError(409, "job-not-finished",
                      "job " + id + " is " + protocol::to_string(job->state) +
                          "; a rerun starts from a finished job");
  }
  const auto stored = store_.get(id);
  if (!stored) return std::nullopt;
  RerunSource source;
  const auto uploads = options_.data_dir / "jobs" / id / "uploads";
  std::vector<std::string> fields = {"left", "right", "background_left", "background_right",
                                     "calibration"};
  fields.insert(fields.end(), pipeline::kGuidancePictures.begin(),
                pipeline::kGuidancePictures.end());
  for (const auto& field : fields) {
    if (!stored->inputs.contains(field)) continue;
    const std::string filename = stored->inputs.at(field).get<std::string>();
    try {
      source.files.push_back({field, filename, pipeline::read_file(uploads / filename)});
    } catch (const std::exception&) {
      throw SubmitError(409, "job-gone", "job " + id + "'s uploads are gone (" + filename + ")");
    }
  }
  source.params = stored->inputs.value("params", nlohmann::json::object());
  source.box = stored->inputs.value("box", std::string());
  return source;
}

void JobManager::start() {
  std::vector<protocol::Job> requeued, interrupted, held;
  {
    const std::lock_guard lock(mutex_);
    stopping_ = false;
    // Finished jobs stay in the store until someone asks for them.
    for (auto& stored : store_.unfinished()) {
      Live live;
      live.job = stored.job;
      const bool unfinished = !protocol::is_terminal(live.job.state);
      // A kill between a stage's manifest write and the store's record of that stage leaves
      // finished artifacts out of the stored list; the manifest is the authority.
      if (unfinished)
        merge_artifacts(live.job, pipeline::finished_artifacts(work_dir(live.job.id)));
      if (unfinished && options_.resume_interrupted_jobs && live.job.state == JobState::paused) {
        // Paused before the stop: it stays paused (held in the queue) until someone resumes it,
        // and then continues after its last finished stage.
        live.control->request_pause();
        live.job.error.clear();
        queue_.push_back(live.job.id);
        held.push_back(live.job);
      } else if (unfinished && options_.resume_interrupted_jobs) {
        live.job.state = JobState::queued;
        live.job.error.clear();
        queue_.push_back(live.job.id);
        requeued.push_back(live.job);
      } else if (unfinished) {
        live.job.error = std::string("the server stopped while the job was ") +
                         protocol::to_string(live.job.state) + "; it was not resumed";
        live.job.state = JobState::interrupted;
        interrupted.push_back(live.job);
      }
      jobs_[live.job.id] = std::move(live);
    }
  }
  for (const auto& j : requeued) {
    hub_.publish(j.id, protocol::LogEventData{"info",
                                              "queued again after a server restart; it "
                                              "resumes after its last finished stage"});
    publish_state(j);
  }
  for (const auto& j : interrupted) {
    publish_state(j);
    retire(j.id);
  }
  for (const auto& j : held) {
    hub_.publish(j.id, protocol::LogEventData{"info",
                                              "paused when the server stopped; it stays paused "
                                              "until resumed"});
    publish_state(j);
  }
  // One arm paints one job at a time.
  const int workers = options_.arm ? 1 : std::max(1, options_.jobs.workers);
  for (int i = 0; i < workers; ++i) {
    workers_.emplace_back([this] { worker_loop(); });
  }
}

void JobManager::stop() {
  {
    const std::lock_guard lock(mutex_);
    if (stopping_ && workers_.empty()) return;
    stopping_ = true;
    for (auto& [id, live] : jobs_) {
      if (live.job.state == JobState::running || live.job.state == JobState::paused ||
          live.job.state == JobState::awaiting_canvas) {
        // Also wakes a job paused at a checkpoint; a held (queued) one is not running at all.
        if (std::find(queue_.begin(), queue_.end(), id) == queue_.end()) {
          live.control->request_cancel();
        }
      }
    }
  }
  wake_.notify_all();
  for (auto& w : workers_) {
    if (w.joinable()) w.join();
  }
  workers_.clear();
}

std::string JobManager::new_id() {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string id;
  for (int i = 0; i < 2; ++i) {
    auto v = rng_();
    for (int k = 0; k < 16; ++k, v >>= 4)
      id.push_back(kHex[v & 0xF]);
  }
  return id;
}

std::optional<SubmitResult> JobManager::replay(const Submission& submission) const {
  const std::string& key = submission.idempotency_key;
  if (key.empty()) {
    return std::nullopt;
  }
  auto existing = store_.find_by_idempotency_key(key);
  if (!existing) {
    return std::nullopt;
  }
  if (existing->fingerprint != submission.fingerprint) {
    throw SubmitError(422, "idempotency-key-reused",
                      "Idempotency-Key was already used for a different request", "Idempotency-Key",
                      "already used for a different request");
  }
  const std::lock_guard lock(mutex_);
  const auto live = jobs_.find(existing->job.id);
  return SubmitResult{live == jobs_.end() ? existing->job : live->second.job, true};
}

std::string JobManager::reserve_id(const std::string& key) {
  const std::lock_guard lock(mutex_);
  if (stopping_) {
    throw SubmitError(503, "shutting-down", "the server is shutting down");
  }
  if (queue_.size() >= options_.jobs.queue_capacity) {
    throw SubmitError(
        429, "queue-full",
        "the job queue is full (" + std::to_string(queue_.size()) + " jobs waiting); retry later");
  }
  if (!key.empty() && !submitting_keys_.insert(key).second) {
    throw SubmitError(409, "idempotency-key-in-flight",
                      "a request with this Idempotency-Key is still being processed");
  }
  return new_id();
}

StoredJob JobManager::store_submission(const std::string& id, const Submission& submission) {
  StoredJob stored;
  stored.job.id = id;
  stored.job.state = JobState::queued;
  stored.job.created = stored.job.updated = rfc3339_now();
  stored.idempotency_key = submission.idempotency_key;
  stored.fingerprint = submission.fingerprint;
  const auto uploads = options_.data_dir / "jobs" / id / "uploads";
  std::filesystem::create_directories(uploads);
  for (const auto& f : submission.files) {
    pipeline::write_file_atomic(uploads / f.filename, std::string(f.bytes));
    stored.inputs[f.name] = f.filename;
  }
  stored.inputs["params"] = submission.params;
  if (!submission.box.empty()) {
    stored.inputs["box"] = submission.box;
  }
  if (!submission.parent.empty()) {
    stored.inputs["parent"] = submission.parent;
    stored.job.parent = submission.parent;
  }
  store_.insert(stored);
  return stored;
}

SubmitResult JobManager::submit(const Submission& submission) {
  if (auto replayed = replay(submission)) {
    return *replayed;
  }
  try {
    validate_params(options_.stages, submission);
  } catch (const pipeline::ParamError& e) {
    throw SubmitError(422, "invalid-params", e.what(), "params." + e.field(), e.reason());
  } catch (const pipeline::InputError& e) {
    throw SubmitError(422, "invalid-input", e.input() + ": " + e.reason(), e.input(), e.reason());
  } catch (const std::exception& e) {
    throw SubmitError(422, "invalid-params", std::string("params: ") + e.what(), "params",
                      e.what());
  }
  const std::string& key = submission.idempotency_key;
  const std::string id = reserve_id(key);
  struct KeyRelease {
    JobManager& m;
    const std::string& key;
    ~KeyRelease() {
      if (key.empty()) {
        return;
      }
      const std::lock_guard lock(m.mutex_);
      m.submitting_keys_.erase(key);
    }
  } release{*this, key};
  const StoredJob stored = store_submission(id, submission);
  {
    const std::lock_guard lock(mutex_);
    Live live;
    live.job = stored.job;
    jobs_[id] = std::move(live);
  }
  // The "queued" event goes out before a worker can see the job, so no watcher ever reads
  // "running" before "queued".
  publish_state(stored.job);
  {
    const std::lock_guard lock(mutex_);
    // A cancel or pause may have come in meanwhile (a cancelled job may even have left memory).
    const auto live = jobs_.find(id);
    const JobState now = live == jobs_.end() ? JobState::cancelled : live->second.job.state;
    if (now == JobState::queued || now == JobState::paused) {
      queue_.push_back(id);
    }
  }
  wake_.notify_one();
  return {*get(id), false};
}

std::optional<protocol::Job> JobManager::stored_job(const std::string& id) const {
  auto stored = store_.get(id);
  if (!stored) return std::nullopt;
  return std::move(stored->job);
}

JobActionOutcome JobManager::evicted_outcome(const std::string& id, protocol::Job& job) const {
  auto stored = stored_job(id);
  if (!stored) return JobActionOutcome::not_found;
  job = std::move(*stored);
  return JobActionOutcome::already_finished;
}

std::optional<protocol::Job> JobManager::get(const std::string& id) const {
  {
    const std::lock_guard lock(mutex_);
    const auto it = jobs_.find(id);
    if (it != jobs_.end()) return it->second.job;
  }
  // Not in memory: finished before the most recent ones (retire() persisted it first).
  return stored_job(id);
}

std::vector<protocol::Job> JobManager::list(std::size_t limit,
                                            std::optional<protocol::JobState> state) const {
  // The unfinished jobs' live view (progress, a state not yet written through) wins over the
  // stored one; a finished job's stored view is final, so the store serves the history.
  std::map<std::string, protocol::Job> unfinished;
  {
    const std::lock_guard lock(mutex_);
    for (const auto& [id, live] : jobs_) {
      if (!protocol::is_terminal(live.job.state) || live.unpersisted) {
        unfinished.emplace(id, live.job);
      }
    }
  }
  std::vector<protocol::Job> out;
  if (limit == 0) return out;
  store_.visit_newest(state, [&](const protocol::Job& stored) {
    const auto live = unfinished.find(stored.id);
    // A stored final state is newer than a copy taken before the job ended; a final state only
    // in memory (its write failed) is newer than the row.
    const bool use_live = live != unfinished.end() && (!protocol::is_terminal(stored.state) ||
                                                       protocol::is_terminal(live->second.state));
    const protocol::Job& job = use_live ? live->second : stored;
    if (!state || job.state == *state) out.push_back(job);
    return out.size() < limit;
  });
  return out;
}

std::map<std::string, long> JobManager::counts_by_state() const {
  std::map<std::string, long> counts;
  for (const auto s :
       {JobState::queued, JobState::running, JobState::paused, JobState::succeeded,
        JobState::failed, JobState::cancelled, JobState::interrupted, JobState::awaiting_canvas}) {
    counts[protocol::to_string(s)] = 0;
  }
  // Finished jobs from the store (it has every one); unfinished ones from memory, which is ahead.
  for (const auto& [name, n] : store_.count_by_state()) {
    if (counts.contains(name) && protocol::is_terminal(protocol::job_state_from_string(name))) {
      counts[name] = n;
    }
  }
  const std::lock_guard lock(mutex_);
  for (const auto& [id, live] : jobs_) {
    // (An unpersisted finished job is in the store under an unfinished state: counted here.)
    if (!protocol::is_terminal(live.job.state) || live.unpersisted) {
      ++counts[protocol::to_string(live.job.state)];
    }
  }
  return counts;
}

nlohmann::json JobManager::last_arm_state() const {
  FramePtr frame;
  {
    const std::lock_guard lock(mutex_);
    frame = last_arm_;
  }
  return frame ? nlohmann::json::parse(*frame->text) : nlohmann::json();
}

std::size_t JobManager::queued() const {
  const std::lock_guard lock(mutex_);
  return queue_.size();
}

JobActionOutcome JobManager::cancel(const std::string& id, protocol::Job& job) {
  bool was_queued = false;
  {
    const std::lock_guard lock(mutex_);
    const auto it = jobs_.find(id);
    if (it == jobs_.end()) {
      // Only finished jobs leave memory.
      auto stored = stored_job(id);
      if (!stored) return JobActionOutcome::not_found;
      job = std::move(*stored);
      return JobActionOutcome::already_finished;
    }
    auto& live = it->second;
    if (protocol::is_terminal(live.job.state)) {
      job = live.job;
      return JobActionOutcome::already_finished;
    }
    live.user_cancelled = true;
    live.control->request_cancel();
    const auto q = std::find(queue_.begin(), queue_.end(), id);
    if (q != queue_.end()) {
      queue_.erase(q);
      was_queued = true;
    }
  }
  if (!was_queued) {
    job = *get(id);
    return JobActionOutcome::requested;
  }
  job = mutate(
      id,
      [](protocol::Job& j) {
        j.state = JobState::cancelled;
        j.error = "cancelled before it started";
      },
      true);
  publish_state(job);
  job = *get(id);
  retire(id);
  return JobActionOutcome::done;
}

void JobManager::worker_loop() {
  if (options_.jobs.worker_nice != 0) {
    // Per thread on Linux: only this worker (and threads it starts) runs at the lower priority.
    const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
    const int current = ::getpriority(PRIO_PROCESS, tid);
    (void)::setpriority(PRIO_PROCESS, tid,
                        std::clamp(current + options_.jobs.worker_nice, -20, 19));
  }
  while (true) {
    std::string id;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || next_runnable() != queue_.end(); });
      if (stopping_) return;
      const auto next = next_runnable();
      id = *next;
      queue_.erase(next);
      auto& live = jobs_.at(id);
      live.job.state = JobState::running;
      live.started = std::chrono::steady_clock::now();
    }
    run_one(id);
  }
}

namespace {

// The job's inputs from its stored record: the uploads it lists, its params and guidance.
pipeline::JobInputs job_inputs(const StoredJob& stored, const std::filesystem::path& uploads) {
  const nlohmann::json& spec = stored.inputs;
  auto file = [&](const char* name) -> std::optional<std::filesystem::path> {
    if (!spec.contains(name)) return std::nullopt;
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
  if (spec.contains("box")) inputs.guidance.box = spec.at("box").get<std::string>();
  return inputs;
}

}  // namespace

pipeline::RunOptions JobManager::run_options(const StoredJob& stored,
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
    const auto parent = work_dir(parent_id);
    if (std::filesystem::exists(parent / "manifest.json")) {
      run.parent = parent;
      run.parent_id = parent_id;
    }
  }
  return run;
}

void JobManager::run_one(const std::string& id) {
  std::shared_ptr<pipeline::JobControl> control;
  {
    const std::lock_guard lock(mutex_);
    control = jobs_.at(id).control;
  }
  publish_state(mutate(
      id, [](protocol::Job& j) { j.error.clear(); }, true));
  pipeline::JobResult result;
  try {
    const auto stored = store_.get(id);
    if (!stored) throw std::runtime_error("the job's record is missing from the job store");
    const auto inputs = job_inputs(*stored, options_.data_dir / "jobs" / id / "uploads");
    Reporter reporter(*this, id);
    auto stages = options_.stages();
    result = pipeline::run_job(inputs, stages, work_dir(id), reporter,
                               run_options(*stored, control.get()));
  } catch (const std::exception& e) {
    result.outcome = pipeline::JobOutcome::failed;
    result.error = e.what();
  }
  finish_run(id, *control, result);
}

void JobManager::finish_run(const std::string& id, const pipeline::JobControl& control,
                            const pipeline::JobResult& result) {
  JobState final_state = result.succeeded()                                  ? JobState::succeeded
                         : result.outcome == pipeline::JobOutcome::cancelled ? JobState::cancelled
                                                                             : JobState::failed;
  std::string error = result.succeeded() ? std::string() : result.error;
  bool user_cancelled = false;
  bool stopping = false;
  {
    const std::lock_guard lock(mutex_);
    user_cancelled = jobs_.at(id).user_cancelled;
    stopping = stopping_;
  }
  if (final_state == JobState::cancelled && !user_cancelled && stopping) {
    // Stopped by shutdown at a checkpoint: the job directory holds every finished stage, and
    // the next start resumes it (a paused job stays paused). Not a user-visible failure.
    final_state = control.paused() ? JobState::paused : JobState::queued;
    error.clear();
  }
  const auto job = mutate(
      id,
      [&](protocol::Job& j) {
        j.state = final_state;
        j.error = error;
        j.alarm = result.alarm;
        j.nothing_painted = result.succeeded() ? result.nothing_painted : std::string();
        merge_artifacts(j, result.unfinished_artifacts);  // a cancelled job keeps its canvas so far
        if (final_state == JobState::succeeded) j.progress = 1.0;
      },
      true);
  if (protocol::is_terminal(final_state)) hub_.forget_latest(id);
  publish_state(job);
  if (protocol::is_terminal(final_state)) retire(id);
}

void JobManager::retire(const std::string& id) {
  const std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  // A job whose final state is not in the store yet (its write failed) stays in memory.
  if (it == jobs_.end() || it->second.unpersisted) return;
  finished_.push_back(id);
  while (finished_.size() > options_.jobs.finished_jobs_in_memory) {
    jobs_.erase(finished_.front());
    finished_.pop_front();
  }
}

std::deque<std::string>::iterator JobManager::next_runnable() {
  return std::find_if(queue_.begin(), queue_.end(),
                      [this](const std::string& id) { return !jobs_.at(id).control->paused(); });
}

void JobManager::checkpoint_reached(const std::string& id, bool paused) {
  bool changed = false;
  const auto job = mutate(
      id,
      [&](protocol::Job& j) {
        const auto& control = *jobs_.at(id).control;
        if (control.cancelled()) return;
        // Checked under the manager's lock, after resume() withdrew the pause or before it saw
        // it: both orders end in the state the control says.
        if (paused && control.paused() &&
            (j.state == JobState::running || j.state == JobState::awaiting_canvas)) {
          // A job paused while awaiting a canvas photo asks for it again once resumed.
          j.state = JobState::paused;
          changed = true;
        } else if (!paused && j.state == JobState::paused) {
          j.state = JobState::running;
          changed = true;
        }
      },
      false);
  if (changed) {
    persist_or_keep(job);
    publish_state(job);
  }
}

JobActionOutcome JobManager::pause(const std::string& id, protocol::Job& job) {
  bool now_held = false;
  {
    const std::lock_guard lock(mutex_);
    const auto it = jobs_.find(id);
    if (it == jobs_.end()) return evicted_outcome(id, job);
    auto& live = it->second;
    job = live.job;
    if (protocol::is_terminal(live.job.state)) return JobActionOutcome::already_finished;
    if (live.job.state == JobState::paused) return JobActionOutcome::done;
    live.control->request_pause();
    if (live.job.state == JobState::running || live.job.state == JobState::awaiting_canvas) {
      return JobActionOutcome::requested;
    }
    now_held = true;  // queued: it stays in the queue, and workers pass it over
  }
  if (now_held) {
    job = mutate(
        id, [](protocol::Job& j) { j.state = JobState::paused; }, true);
    publish_state(job);
    job = *get(id);
  }
  return JobActionOutcome::done;
}

JobActionOutcome JobManager::resume(const std::string& id, protocol::Job& job) {
  bool was_held = false;
  bool was_paused = false;
  {
    const std::lock_guard lock(mutex_);
    const auto it = jobs_.find(id);
    if (it == jobs_.end()) return evicted_outcome(id, job);
    auto& live = it->second;
    job = live.job;
    if (protocol::is_terminal(live.job.state)) return JobActionOutcome::already_finished;
    // Also withdraws a pause a running job has not reached yet.
    live.control->resume();
    was_paused = live.job.state == JobState::paused;
    was_held = was_paused && std::find(queue_.begin(), queue_.end(), id) != queue_.end();
  }
  if (!was_paused) return JobActionOutcome::done;
  bool changed = false;
  job = mutate(
      id,
      [&](protocol::Job& j) {
        if (j.state != JobState::paused) return;
        j.state = was_held ? JobState::queued : JobState::running;
        changed = true;
      },
      true);
  if (changed) publish_state(job);
  job = *get(id);
  // Only now may a worker take it: the reply and the events say "queued" before "running".
  if (was_held) wake_.notify_all();
  return JobActionOutcome::done;
}

}  // namespace easel::server
