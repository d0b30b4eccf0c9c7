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

// What a node's arm (NodeRecord::arm, empty for the 2D model) is called in a job's request.
std::string arm_kind(const std::string& arm) {
  return arm.empty() ? "model" : arm;
}

void merge_artifacts(protocol::Job& job, const std::vector<std::string>& names) {
  for (const auto& name : names) {
    if (std::find(job.artifacts.begin(), job.artifacts.end(), name) == job.artifacts.end())
      job.artifacts.push_back(name);
  }
}

}  // namespace

std::optional<std::string> arm_request_problem(const std::string& arm) {
  for (const char* kind : {"model", "sim", "ur", "grbl"})
    if (arm == kind) return std::nullopt;
  return "'" + arm.substr(0, 64) + "' is not a kind of arm (model, sim, ur or grbl)";
}

std::optional<std::string> node_name_problem(const std::string& name) {
  const bool printable =
      std::all_of(name.begin(), name.end(), [](char c) { return c > ' ' && c < 0x7f; });
  if (!name.empty() && name.size() <= 64 && printable) return std::nullopt;
  return "a node name is 1 to 64 printable characters without spaces";
}

// Turns the pipeline's callbacks (on the worker thread) into job state and hub events.
class JobManager::Reporter final : public pipeline::Observer {
 public:
  Reporter(JobManager& m, std::string id) : m_(m), id_(std::move(id)) {}

  void on_stage(const pipeline::StageEvent& e) override {
    const bool finished =
        e.status == pipeline::StageStatus::succeeded || e.status == pipeline::StageStatus::skipped;
    index_ = e.index;
    count_ = std::max(1, e.count);
    // Listed, and stored, before the event goes out: a client (of any node) fetches an artifact
    // as soon as it hears of it, and the artifacts route serves only what the job lists.
    if (!e.artifacts.empty()) {
      m_.mutate(
          id_, [&](protocol::Job& j) { merge_artifacts(j, e.artifacts); }, true);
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
  Hold hold = Hold::keep;
  {
    const std::lock_guard lock(mutex_);
    const auto it = jobs_.find(job.id);
    if (it != jobs_.end() && it->second.lost) return;
    if (it != jobs_.end() && it->second.released) hold = Hold::release;
  }
  bool ok = true;
  try {
    store_.update(job, node(), hold);
  } catch (const JobNotHeld& e) {
    // Its lease ran out (this node lost the store for longer than a lease) and another node took
    // the job over: this node stops its run and writes nothing more of it.
    std::fprintf(stderr, "easel: job %s: %s; stopping it here\n", job.id.c_str(), e.what());
    const std::lock_guard lock(mutex_);
    const auto it = jobs_.find(job.id);
    if (it != jobs_.end()) {
      it->second.lost = true;
      it->second.control->request_cancel();
    }
    return;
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

FramePtr JobManager::publish_job_event(const protocol::Job& job) {
  try {
    return hub_.publish(
        job.id, protocol::JobEventData{job.state, job.error, job.alarm, job.nothing_painted});
  } catch (const std::exception& e) {
    // The hub could not reserve sequence numbers in the store: no event goes out (watchers
    // read the state over HTTP), the state change itself stands.
    std::fprintf(stderr, "easel: job %s: state event not sent: %s\n", job.id.c_str(), e.what());
    return nullptr;
  }
}

void JobManager::publish_state(const protocol::Job& job) {
  const FramePtr frame = publish_job_event(job);
  if (!frame) {
    persist_or_keep(job);
    return;
  }
  mutate(
      job.id, [&](protocol::Job& j) { j.last_seq = frame->seq; }, true);
}

std::filesystem::path JobManager::jobs_root() const {
  return options_.fleet.jobs_dir.empty() ? options_.data_dir / "jobs" : options_.fleet.jobs_dir;
}

std::filesystem::path JobManager::work_dir(const std::string& id) const {
  return jobs_root() / id / "work";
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
  const auto uploads = jobs_root() / id / "uploads";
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
  {
    const std::lock_guard lock(mutex_);
    stopping_ = false;
    beating_ = true;
  }
  const auto& fleet = options_.fleet;
  store_.register_node(
      {node(), fleet.home, fleet.address, options_.arm ? options_.arm->driver_name() : "", ""},
      fleet.lease);
  recover_own_jobs();
  // One arm paints one job at a time.
  const int workers = options_.arm ? 1 : std::max(1, options_.jobs.workers);
  for (int i = 0; i < workers; ++i) {
    workers_.emplace_back([this] { worker_loop(); });
  }
  heartbeat_ = std::thread([this] { heartbeat_loop(); });
}

void JobManager::recover_own_jobs() {
  (void)store_.release_held(node());
  // The jobs this node ran when it stopped (it released them then, or it was killed): they carry
  // its name. Jobs that never ran wait in the queue either way.
  for (auto& stored : store_.unfinished()) {
    const protocol::Job& job = stored.job;
    if (job.node != node()) continue;
    if (!options_.resume_interrupted_jobs) {
      const std::string was = protocol::to_string(job.state);
      bool changed = false;
      try {
        const auto now = store_.change_unheld(job.id, [&](protocol::Job& j) {
          if (protocol::is_terminal(j.state)) return false;
          j.error = "the server stopped while the job was " + was + "; it was not resumed";
          j.state = JobState::interrupted;
          merge_artifacts(j, pipeline::finished_artifacts(work_dir(j.id)));
          j.updated = rfc3339_now();
          changed = true;
          return true;
        });
        if (now && changed) (void)announce_unheld(*now);
      } catch (const JobNotHeld&) {
        // Another node took it meanwhile: it is that node's now.
      }
    } else if (job.state == JobState::paused) {
      hub_.publish(job.id, protocol::LogEventData{"info",
                                                  "paused when the server stopped; it stays "
                                                  "paused until resumed"});
    }
  }
}

void JobManager::stop() {
  {
    const std::lock_guard lock(mutex_);
    if (stopping_ && workers_.empty()) return;
    stopping_ = true;
    for (auto& [id, live] : jobs_) {
      // Also wakes a job paused at a checkpoint.
      if (!live.released && !protocol::is_terminal(live.job.state)) live.control->request_cancel();
    }
  }
  wake_.notify_all();
  for (auto& w : workers_) {
    if (w.joinable()) w.join();
  }
  workers_.clear();
  // The leases are renewed until the last run has reached its boundary and released its job.
  {
    const std::lock_guard lock(mutex_);
    beating_ = false;
  }
  beat_wake_.notify_all();
  if (heartbeat_.joinable()) heartbeat_.join();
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
  // The store's queue is every node's: read outside the lock (a store round trip).
  const std::size_t waiting = queued();
  const std::lock_guard lock(mutex_);
  if (stopping_) {
    throw SubmitError(503, "shutting-down", "the server is shutting down");
  }
  if (waiting >= options_.jobs.queue_capacity) {
    throw SubmitError(
        429, "queue-full",
        "the job queue is full (" + std::to_string(waiting) + " jobs waiting); retry later");
  }
  if (!key.empty() && !submitting_keys_.insert(key).second) {
    throw SubmitError(409, "idempotency-key-in-flight",
                      "a request with this Idempotency-Key is still being processed");
  }
  return new_id();
}

StoredJob JobManager::submission_row(const std::string& id, const Submission& submission) {
  StoredJob stored;
  stored.job.id = id;
  stored.job.state = JobState::queued;
  stored.job.created = stored.job.updated = rfc3339_now();
  stored.idempotency_key = submission.idempotency_key;
  stored.fingerprint = submission.fingerprint;
  const auto uploads = jobs_root() / id / "uploads";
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
  stored.job.requested_arm = submission.arm;
  stored.job.requested_node = submission.node;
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
  check_fleet_request(submission);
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
  StoredJob stored = submission_row(id, submission);
  // The "queued" event goes out before the row exists, so no worker of any node can announce
  // "running" first.
  try {
    stored.job.last_seq =
        hub_.publish(id, protocol::JobEventData{stored.job.state, "", "", ""})->seq;
  } catch (const std::exception& e) {
    // The hub could not reserve sequence numbers in the store: watchers read the state over HTTP.
    std::fprintf(stderr, "easel: job %s: state event not sent: %s\n", id.c_str(), e.what());
  }
  store_.insert(stored);
  {
    const std::lock_guard lock(mutex_);
    work_posted_ = true;
  }
  wake_.notify_one();
  return {*get(id), false};
}

void JobManager::check_fleet_request(const Submission& submission) const {
  if (submission.arm.empty() && submission.node.empty()) return;
  // Registered nodes, stopped ones too: a job may wait for its arm's server to come back.
  const auto nodes = store_.nodes();
  std::string known;
  bool kind_found = submission.arm.empty(), node_found = submission.node.empty(), both = false;
  for (const auto& n : nodes) {
    const bool kind = submission.arm.empty() || arm_kind(n.arm) == submission.arm;
    const bool named = submission.node.empty() || n.name == submission.node;
    kind_found = kind_found || kind;
    node_found = node_found || named;
    both = both || (kind && named);
    known += (known.empty() ? "" : ", ") + n.name + " (" + arm_kind(n.arm) + ")";
  }
  if (both) return;
  const bool blame_node = !node_found || (kind_found && !submission.node.empty());
  const std::string field = blame_node ? "node" : "arm";
  const std::string reason =
      blame_node && !node_found ? "no server of this store is named '" + submission.node + "'"
      : blame_node ? "server '" + submission.node + "' does not paint with " + submission.arm
                   : "no server of this store paints with " + submission.arm;
  throw SubmitError(422, "no-such-arm", reason + " (servers: " + known + ")", field, reason);
}

std::optional<protocol::Job> JobManager::stored_job(const std::string& id) const {
  auto stored = store_.get(id);
  if (!stored) return std::nullopt;
  return std::move(stored->job);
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
  // The store has every node's jobs; a state change is written before anyone hears of it.
  for (const auto& [name, n] : store_.count_by_state()) {
    if (counts.contains(name)) counts[name] = n;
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

protocol::NodeList JobManager::nodes() const {
  protocol::NodeList list;
  for (auto& n : store_.nodes())
    list.nodes.push_back({n.name, n.address, n.arm, n.heartbeat, n.name == node()});
  return list;
}

std::size_t JobManager::queued() const {
  return static_cast<std::size_t>(store_.count_waiting());
}

JobActionOutcome JobManager::cancel(const std::string& id, protocol::Job& job) {
  {
    const std::lock_guard lock(mutex_);
    const auto it = jobs_.find(id);
    if (it != jobs_.end() && protocol::is_terminal(it->second.job.state)) {
      job = it->second.job;
      return JobActionOutcome::already_finished;
    }
    if (it != jobs_.end() && !it->second.released) {
      // Running here: it stops at its next checkpoint.
      auto& live = it->second;
      live.user_cancelled = true;
      live.control->request_cancel();
      job = live.job;
      return JobActionOutcome::requested;
    }
  }
  return act_in_store(id, JobRequest::cancel, job);
}

namespace {

// What a cancel, pause or resume does to a job nobody holds; false when it changes nothing.
bool change_waiting_job(protocol::Job& j, JobRequest what) {
  switch (what) {
    case JobRequest::cancel:
      j.error =
          j.node.empty() ? "cancelled before it started" : "cancelled while it waited to resume";
      j.state = JobState::cancelled;
      return true;
    case JobRequest::pause:
      // Held in the queue; a job released by a stopped node (running) waits there too.
      if (j.state == JobState::paused) return false;
      j.state = JobState::paused;
      return true;
    case JobRequest::resume:
      if (j.state != JobState::paused) return false;
      j.state = JobState::queued;
      return true;
  }
  return false;
}

}  // namespace

JobActionOutcome JobManager::act_in_store(const std::string& id, JobRequest what,
                                          protocol::Job& job) {
  // A holder may release the job between the two steps (its run ended): then look again.
  for (int attempt = 0; attempt < 3; ++attempt) {
    try {
      bool finished = false;
      bool changed = false;
      const auto stored = store_.change_unheld(id, [&](protocol::Job& j) {
        finished = protocol::is_terminal(j.state);
        changed = !finished && change_waiting_job(j, what);
        if (changed) j.updated = rfc3339_now();
        return changed;
      });
      if (!stored) return JobActionOutcome::not_found;
      job = *stored;
      if (finished) return JobActionOutcome::already_finished;
      if (changed) job = announce_unheld(job);
      if (changed && what == JobRequest::resume) {
        {
          const std::lock_guard lock(mutex_);
          work_posted_ = true;
        }
        wake_.notify_all();
      }
      return JobActionOutcome::done;
    } catch (const JobNotHeld& e) {
      // Another node runs it (or this one, in the moment between its claim and its memory):
      // its holder acts at its next heartbeat.
      if (store_.request(id, e.holder(), what)) {
        job = stored_job(id).value_or(job);
        return JobActionOutcome::requested;
      }
    }
  }
  job = stored_job(id).value_or(job);
  return JobActionOutcome::requested;
}

protocol::Job JobManager::announce_unheld(const protocol::Job& job) {
  const FramePtr frame = publish_job_event(job);
  if (!frame) return job;
  try {
    if (auto now = store_.change_unheld(job.id, [&](protocol::Job& j) {
          if (j.last_seq >= frame->seq) return false;
          j.last_seq = frame->seq;
          return true;
        })) {
      return *now;
    }
  } catch (const std::exception&) {
    // Claimed meanwhile (a resumed job): its holder writes its own events' numbers.
  }
  return job;
}

void JobManager::worker_loop() {
  if (options_.jobs.worker_nice != 0) {
    // Per thread on Linux: only this worker (and threads it starts) runs at the lower priority.
    const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
    const int current = ::getpriority(PRIO_PROCESS, tid);
    (void)::setpriority(PRIO_PROCESS, tid,
                        std::clamp(current + options_.jobs.worker_nice, -20, 19));
  }
  std::string last_error;
  bool look_again = false;  // a job just ended: the queue may hold more at once
  while (look_again ? !stopping() : wait_for_work()) {
    look_again = false;
    std::optional<Claim> claim;
    try {
      claim = store_.claim(node(), arm_kind(options_.arm ? options_.arm->driver_name() : ""),
                           options_.fleet.lease);
      last_error.clear();
    } catch (const std::exception& e) {
      // The store is unreachable: said once, tried again at the next poll.
      if (e.what() != last_error) std::fprintf(stderr, "easel: cannot claim jobs: %s\n", e.what());
      last_error = e.what();
      continue;
    }
    if (!claim) continue;
    look_again = true;
    const std::string id = claim->job.job.id;
    if (adopt(std::move(*claim))) run_one(id);
  }
}

bool JobManager::stopping() const {
  const std::lock_guard lock(mutex_);
  return stopping_;
}

bool JobManager::wait_for_work() {
  std::unique_lock lock(mutex_);
  wake_.wait_for(lock, options_.fleet.poll, [this] { return stopping_ || work_posted_; });
  work_posted_ = false;
  return !stopping_;
}

std::string JobManager::not_resumable(const Claim& claim) const {
  const protocol::Job& job = claim.job.job;
  if (!options_.resume_interrupted_jobs) {
    return std::string("the server stopped while the job was ") + protocol::to_string(job.state) +
           "; it was not resumed";
  }
  if (claim.taken_from.empty() || job.stage != "paint") return {};
  // The canvas is physical: strokes painted on a real arm are not on another arm's canvas, and a
  // simulated canvas is not a real one.
  std::string theirs;
  for (const auto& n : store_.nodes()) {
    if (n.name == claim.taken_from) theirs = n.arm;
  }
  const std::string mine = options_.arm ? options_.arm->driver_name() : "";
  const auto real = [](const std::string& kind) { return !kind.empty() && kind != "sim"; };
  if (!real(theirs) && !real(mine)) return {};
  return "node '" + claim.taken_from +
         "' stopped while the job was painting with a real arm; a canvas is physical, so the job "
         "is not resumed on another arm: rerun it with a new canvas";
}

bool JobManager::adopt(Claim claim) {
  protocol::Job job = std::move(claim.job.job);
  const std::string id = job.id;
  const bool ran_before = !job.node.empty() || job.state != JobState::queued;
  // A kill between a stage's manifest write and the store's record of that stage leaves finished
  // artifacts out of the stored list; the manifest is the authority.
  if (ran_before) merge_artifacts(job, pipeline::finished_artifacts(work_dir(id)));
  std::optional<JobState> settle_as;
  std::string why = not_resumable(claim);
  if (claim.request == JobRequest::cancel) {
    settle_as = JobState::cancelled;
    why = "cancelled while its node had it";
  } else if (job.state == JobState::paused || claim.request == JobRequest::pause) {
    settle_as = JobState::paused;  // held in the queue again, by nobody
    why.clear();
  } else if (ran_before && !why.empty()) {
    settle_as = JobState::interrupted;
  }
  job.node = node();
  {
    const std::lock_guard lock(mutex_);
    Live live;
    live.job = job;
    live.claimed = std::chrono::steady_clock::now();
    if (settle_as) {
      live.job.state = *settle_as;
      live.job.error = why;
    } else {
      live.job.state = JobState::running;
      live.started = live.claimed;
      if (stopping_) live.control->request_cancel();  // claimed as the server stops: back it goes
    }
    job = live.job;
    jobs_[id] = std::move(live);
  }
  if (settle_as) {
    settle(id, job);
    return false;
  }
  // The operator's record of who ran what (a fleet's logs together say it once per run).
  std::fprintf(
      stderr, "easel: job %s: running on node %s%s\n", id.c_str(), node().c_str(),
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

void JobManager::settle(const std::string& id, const protocol::Job& job) {
  if (job.state == JobState::paused) {
    hub_.publish(id, protocol::LogEventData{"info",
                                            "paused when its server stopped; it stays paused "
                                            "until resumed"});
  }
  persist_or_keep(job);  // stored before anyone hears of it
  {
    const std::lock_guard lock(mutex_);
    jobs_.at(id).released = true;  // the event's write gives the job up
  }
  publish_state(job);
  if (protocol::is_terminal(job.state)) {
    retire(id);
    return;
  }
  const std::lock_guard lock(mutex_);
  jobs_.erase(id);  // waiting in the store again, nobody's
}

void JobManager::heartbeat_loop() {
  std::string last_error;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      beat_wake_.wait_for(lock, options_.fleet.heartbeat, [this] { return !beating_; });
      if (!beating_) return;
    }
    const auto asked = std::chrono::steady_clock::now();
    try {
      const Renewal renewal = store_.renew(node(), options_.fleet.lease);
      last_error.clear();
      apply_renewal(renewal, asked);
    } catch (const std::exception& e) {
      if (e.what() != last_error)
        std::fprintf(stderr, "easel: cannot renew leases: %s\n", e.what());
      last_error = e.what();
    }
  }
}

void JobManager::apply_renewal(const Renewal& renewal,
                               std::chrono::steady_clock::time_point asked) {
  const std::set<std::string> held(renewal.held.begin(), renewal.held.end());
  std::vector<std::string> lost;
  {
    const std::lock_guard lock(mutex_);
    for (auto& [id, live] : jobs_) {
      // A job claimed after the renewal was asked for may not be in its list yet.
      if (live.released || live.lost || live.claimed > asked || held.contains(id)) continue;
      if (protocol::is_terminal(live.job.state)) continue;
      live.lost = true;
      live.control->request_cancel();
      lost.push_back(id);
    }
  }
  for (const auto& id : lost) {
    std::fprintf(stderr,
                 "easel: job %s: its lease expired and another node took it over; stopping it "
                 "here\n",
                 id.c_str());
  }
  for (const auto& [id, what] : renewal.requests) {
    protocol::Job job;
    switch (what) {
      case JobRequest::cancel:
        (void)cancel(id, job);
        break;
      case JobRequest::pause:
        (void)pause(id, job);
        break;
      case JobRequest::resume:
        (void)resume(id, job);
        break;
    }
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
    const auto inputs = job_inputs(*stored, jobs_root() / id / "uploads");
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
    auto& live = jobs_.at(id);
    if (live.lost) {
      // Another node has the job now: this one forgets it without a word to the store.
      jobs_.erase(id);
      return;
    }
    user_cancelled = live.user_cancelled;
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
      true);  // stored before anyone hears of it: a client listing on the event finds it
  {
    const std::lock_guard lock(mutex_);
    jobs_.at(id).released = true;  // the event's write gives the job up
  }
  if (protocol::is_terminal(final_state)) hub_.forget_latest(id);
  publish_state(job);
  if (protocol::is_terminal(final_state)) {
    retire(id);
    return;
  }
  // Queued again by a stop: it waits in the store for this node's next start, or another node.
  const std::lock_guard lock(mutex_);
  jobs_.erase(id);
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
  {
    const std::lock_guard lock(mutex_);
    const auto it = jobs_.find(id);
    if (it != jobs_.end()) {
      auto& live = it->second;
      job = live.job;
      if (protocol::is_terminal(live.job.state)) return JobActionOutcome::already_finished;
      if (!live.released) {
        if (live.job.state == JobState::paused) return JobActionOutcome::done;
        live.control->request_pause();
        return JobActionOutcome::requested;
      }
    }
  }
  return act_in_store(id, JobRequest::pause, job);
}

JobActionOutcome JobManager::resume(const std::string& id, protocol::Job& job) {
  bool was_paused = false;
  {
    const std::lock_guard lock(mutex_);
    const auto it = jobs_.find(id);
    if (it == jobs_.end() || it->second.released) {
      // Held in the queue, run by another node, or unknown.
    } else {
      auto& live = it->second;
      job = live.job;
      if (protocol::is_terminal(live.job.state)) return JobActionOutcome::already_finished;
      // Also withdraws a pause a running job has not reached yet.
      live.control->resume();
      was_paused = live.job.state == JobState::paused;
      if (!was_paused) return JobActionOutcome::done;
    }
  }
  if (!was_paused) return act_in_store(id, JobRequest::resume, job);
  bool changed = false;
  job = mutate(
      id,
      [&](protocol::Job& j) {
        if (j.state != JobState::paused) return;
        j.state = JobState::running;
        changed = true;
      },
      true);
  if (changed) publish_state(job);
  job = *get(id);
  return JobActionOutcome::done;
}

}  // namespace easel::server
