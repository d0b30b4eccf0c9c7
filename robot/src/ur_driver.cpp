#include "easel/robot/ur_driver.hpp"

#include <chrono>
#include <stdexcept>
#include <thread>

#include "ur_driver_links.hpp"
#include "ur_links.hpp"
#include "ur_safety.hpp"

namespace easel::robot {
namespace {

using Clock = std::chrono::steady_clock;
using detail::LinkError;

Status error(ErrorCode code, std::string message) {
  return Status{code, std::move(message)};
}

bool program_alive(int runtime_state) {
  return runtime_state == detail::kPlaying || runtime_state == detail::kPausing ||
         runtime_state == detail::kPaused || runtime_state == detail::kResuming;
}

/// Safety modes that end the job, with the code and the words a user needs.
std::optional<Status> safety_failure(int safety_mode) {
  const detail::SafetyModeInfo info = detail::safety_mode_info(safety_mode);
  if (info.code == ErrorCode::successful) return std::nullopt;
  return error(info.code, info.meaning + " (safety mode " + info.name + ")");
}

std::string safety_name(int safety_mode) {
  return detail::safety_mode_info(safety_mode).name;
}

std::string runtime_name(int runtime_state) {
  switch (runtime_state) {
    case detail::kStopping:
      return "stopping";
    case detail::kStopped:
      return "stopped";
    case detail::kPlaying:
      return "playing";
    case detail::kPausing:
      return "pausing";
    case detail::kPaused:
      return "paused";
    case detail::kResuming:
      return "resuming";
    default:
      return "unknown (" + std::to_string(runtime_state) + ")";
  }
}

void apply_sample(const detail::RtdeSample& s, ArmState& state) {
  state.joints_rad.assign(s.q.begin(), s.q.end());
  state.tool_position_mm = Eigen::Vector3d(s.tcp_pose[0], s.tcp_pose[1], s.tcp_pose[2]) * 1000.0;
  state.tool_rotation_vector = Eigen::Vector3d(s.tcp_pose[3], s.tcp_pose[4], s.tcp_pose[5]);
  state.wrench = s.tcp_force;
  state.controller_time_s = s.timestamp_s;
  state.safety_status = safety_name(s.safety_mode);
  state.control_program.state = runtime_name(s.runtime_state);
  if (!program_alive(s.runtime_state)) {
    state.control_program.watchdog_armed = false;
    state.control_program.keepalive_age_s = -1.0;
  }
}

}  // namespace

struct UrDriver::Job {
  ExecutionPlan plan;
  std::vector<MotionMessage> messages;  ///< the running program's stream
  std::size_t sent = 0;                 ///< messages of it sent so far
  bool motion_accepted = false;         ///< the program has connected back
  const ExecuteCallbacks* callbacks = nullptr;
  ExecutionResult result;
  int acked = 0;  ///< segments the controller has acknowledged
  int tag = 0;
  bool program_active = false;  ///< a program of ours is (or should be) on the controller
  bool seen_running = false;
  bool awaiting_stopped = false;  ///< after a reconnect: wait until the old program is surely gone
  Clock::time_point program_sent{};
  std::int32_t keepalive = 0;
  Clock::time_point last_keepalive{};
  Clock::time_point last_pause_try{};
  Clock::time_point last_play_try{};
};

UrDriver::UrDriver(UrDriverOptions options)
    : options_(std::move(options)), links_(std::make_unique<Links>()) {
  if (options_.host.empty()) throw std::invalid_argument("UrDriverOptions.host is empty");
  if (options_.io_timeout.count() <= 0)
    throw std::invalid_argument("UrDriverOptions.io_timeout must be > 0");
  if (options_.rtde_frequency_hz <= 0.0 || options_.rtde_frequency_hz > 500.0) {
    throw std::invalid_argument("UrDriverOptions.rtde_frequency_hz must be in (0, 500]");
  }
  if (options_.reconnect_attempts < 0) {
    throw std::invalid_argument("UrDriverOptions.reconnect_attempts must be >= 0");
  }
  if (options_.script.window_messages < 1 || options_.script.window_messages > 1024) {
    throw std::invalid_argument("UrDriverOptions.script.window_messages must be in [1, 1024]");
  }
  // Every register, the watchdog and the read timeout, checked once here rather than mid-job.
  UrProgram probe;
  probe.host = "127.0.0.1";
  probe.port = 1;
  (void)control_program(probe, options_.script);
}

UrDriver::~UrDriver() {
  disconnect();
}

void UrDriver::set_driver_state(DriverState s) {
  std::lock_guard lock(state_mutex_);
  state_.driver_state = s;
}

ArmState UrDriver::state() const {
  std::lock_guard lock(state_mutex_);
  return state_;
}

detail::RtdeSample UrDriver::open_links() {
  links_->connected = false;
  links_->dashboard.close();
  links_->rtde.close();
  links_->dashboard.connect(options_.host, options_.ports.dashboard, options_.io_timeout);
  links_->rtde.connect(options_.host, options_.ports.rtde, options_.io_timeout,
                       options_.rtde_frequency_hz, rtde_registers());
  links_->controller_address = links_->dashboard.remote_address();
  links_->driver_address = links_->dashboard.local_address();
  if (!links_->motion.listening()) {
    links_->motion.listen(links_->driver_address, options_.motion_port);
  }
  const auto sample = links_->rtde.read_sample(options_.io_timeout);
  last_register_ = sample.progress_register;
  last_runtime_state_ = sample.runtime_state;
  {
    std::lock_guard lock(state_mutex_);
    apply_sample(sample, state_);
  }
  links_->connected = true;
  return sample;
}

Status UrDriver::refresh_state() {
  if (executing_) return Status::success();  // the job loop keeps state() live
  if (!links_->connected) return error(ErrorCode::not_connected, "refresh_state: connect() first");
  if (!rtde_stale_) {
    // The idle reader keeps state() live, but may be behind the stream: it drops what waits in the
    // socket and reads a sample of the controller as it is now.
    const auto ticket = ++fresh_requested_;
    const auto until = std::chrono::steady_clock::now() + 2 * options_.io_timeout;
    while (fresh_served_ < ticket && !rtde_stale_ && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    if (fresh_served_ >= ticket) return Status::success();
  }
  std::lock_guard lock(rtde_mutex_);
  Status fresh = resubscribe_rtde();
  if (fresh.ok()) rtde_stale_ = false;
  return fresh;
}

Status UrDriver::resubscribe_rtde() {
  try {
    links_->rtde.close();
    links_->rtde.connect(options_.host, options_.ports.rtde, options_.io_timeout,
                         options_.rtde_frequency_hz, rtde_registers());
    record_sample(links_->rtde.read_sample(options_.io_timeout));
  } catch (const LinkError& e) {
    return error(e.code(), e.what());
  }
  return Status::success();
}

void UrDriver::record_sample(const detail::RtdeSample& sample) {
  last_register_ = sample.progress_register;
  last_runtime_state_ = sample.runtime_state;
  std::lock_guard state_lock(state_mutex_);
  apply_sample(sample, state_);
}

detail::RtdeRegisters UrDriver::rtde_registers() const {
  return {options_.script.progress_register, options_.script.consumed_register,
          options_.script.keepalive_register};
}

std::string UrDriver::motion_endpoint() const {
  return links_->driver_address + ":" + std::to_string(links_->motion.port());
}

Status UrDriver::check_robot_ready(const detail::RtdeSample& first) {
  // RTDE first, as it is the same on CB3 and e-Series: nothing moves on a mode this driver
  // cannot call safe.
  if (first.robot_mode != detail::kRobotModeRunning) {
    return error(ErrorCode::controller_error,
                 "the arm is not ready (RTDE robot_mode " + std::to_string(first.robot_mode) +
                     ", not 7 RUNNING): power it on and release the brakes");
  }
  if (auto failure = safety_failure(first.safety_mode)) {
    return error(failure->code,
                 "the arm's safety system does not allow motion: " + failure->message);
  }
  const std::string mode = links_->dashboard.command("robotmode", options_.io_timeout);
  if (mode != "Robotmode: RUNNING") {
    return error(ErrorCode::controller_error,
                 "the arm is not ready ('" + mode + "'): power it on and release the brakes");
  }
  const std::string safety = links_->dashboard.command("safetystatus", options_.io_timeout);
  // Controllers before 3.10 / 5.4 do not know the command; RTDE safety_mode still guards the job.
  if (safety.rfind("Safetystatus:", 0) == 0 && safety != "Safetystatus: NORMAL" &&
      safety != "Safetystatus: REDUCED") {
    return error(ErrorCode::protective_stop,
                 "the arm's safety system is not normal ('" + safety + "')");
  }
  return Status::success();
}

Status UrDriver::connect() {
  if (executing_) return error(ErrorCode::controller_error, "connect: a job is running");
  stop_idle_reader();
  std::lock_guard lock(dashboard_mutex_);
  try {
    const detail::RtdeSample first = open_links();
    if (Status ready = check_robot_ready(first); !ready.ok()) {
      links_->dashboard.close();
      links_->rtde.close();
      links_->connected = false;
      set_driver_state(DriverState::disconnected);
      return ready;
    }
  } catch (const LinkError& e) {
    links_->dashboard.close();
    links_->rtde.close();
    links_->connected = false;
    set_driver_state(DriverState::disconnected);
    return error(e.code(), e.what());
  }
  set_driver_state(DriverState::idle);
  start_idle_reader();
  return Status::success();
}

void UrDriver::disconnect() {
  if (executing_) stop();
  // execute() notices the stop within one RTDE sample; wait for it so the links are ours to close.
  for (int i = 0; i < 500 && executing_; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  stop_idle_reader();
  std::lock_guard lock(dashboard_mutex_);
  links_->dashboard.close();
  links_->rtde.close();
  links_->motion.close();
  links_->connected = false;
  set_driver_state(DriverState::disconnected);
}

Status UrDriver::pause() {
  if (!executing_) return error(ErrorCode::invalid_goal, "pause: no job is running");
  pause_requested_ = true;
  pause_pending_ = true;
  resume_pending_ = false;
  std::lock_guard lock(dashboard_mutex_);
  if (!links_->dashboard.is_open()) {
    return error(ErrorCode::connection_failed,
                 "pause: the dashboard link is down; the job stays paused once it is back");
  }
  try {
    links_->dashboard.command_expect("pause", "Pausing program", options_.io_timeout);
  } catch (const LinkError& e) {
    // Not fatal: the job loop retries while the program is playing (e.g. it had not started yet).
    return error(e.code(), e.what());
  }
  set_driver_state(DriverState::paused);
  return Status::success();
}

Status UrDriver::resume() {
  if (!executing_) return error(ErrorCode::invalid_goal, "resume: no job is running");
  pause_requested_ = false;
  pause_pending_ = false;
  const int rs = last_runtime_state_;
  if (rs != detail::kPaused && rs != detail::kPausing) return Status::success();
  resume_pending_ = true;
  std::lock_guard lock(dashboard_mutex_);
  try {
    links_->dashboard.command_expect("play", "Starting program", options_.io_timeout);
  } catch (const LinkError& e) {
    return error(e.code(), e.what());
  }
  set_driver_state(DriverState::executing);
  return Status::success();
}

Status UrDriver::stop() {
  stop_requested_ = true;
  std::string problem;
  // During a job its loop confirms from RTDE that the program stopped (ensure_arm_stopped) and
  // ends the job with what it found; this only makes the stop sooner.
  const std::string reply = dashboard_stop(false, problem);
  if (executing_) return Status::success();
  if (reply.rfind("Stopped", 0) == 0 || reply.rfind("Failed to execute: stop", 0) == 0) {
    return Status::success();  // stopped, or nothing was running
  }
  return error(ErrorCode::controller_error, "stop: " + problem);
}

ExecutionResult UrDriver::execute(const planning::Trajectory& trajectory,
                                  const ExecuteCallbacks& callbacks) {
  ExecutionResult refused;
  if (!links_->connected) {
    refused.status = error(ErrorCode::not_connected, "execute: connect() first");
    return refused;
  }
  if (executing_.exchange(true)) {
    refused.status = error(ErrorCode::invalid_goal, "execute: another job is running");
    return refused;
  }
  stop_requested_ = false;
  pause_requested_ = false;
  pause_pending_ = false;
  resume_pending_ = false;
  Job job;
  job.callbacks = &callbacks;
  try {
    job.plan = build_execution_plan(trajectory, options_.studio, options_.plan);
    for (std::size_t k = 0; k < job.plan.segments.size(); ++k) {
      for (const auto& w : job.plan.segments[k].waypoints) {
        if (w.position_mm.norm() > options_.capabilities.reach_mm) {
          throw std::invalid_argument("segment " + std::to_string(k) + " reaches " +
                                      std::to_string(w.position_mm.norm()) +
                                      " mm from the base, beyond reach_mm " +
                                      std::to_string(options_.capabilities.reach_mm));
        }
      }
    }
  } catch (const std::invalid_argument& e) {
    executing_ = false;
    refused.status = error(ErrorCode::invalid_goal, e.what());
    return refused;
  }
  // The idle reader hands the stream over between two samples; only a stream it lost is reopened.
  std::unique_lock rtde_lock(rtde_mutex_);
  if (rtde_stale_) {
    if (Status fresh = resubscribe_rtde(); !fresh.ok()) {
      executing_ = false;
      refused.status =
          error(fresh.code, "execute: the RTDE stream could not be reopened: " + fresh.message);
      return refused;
    }
    rtde_stale_ = false;
  }
  set_driver_state(DriverState::executing);
  ExecutionResult result = run_job(job);
  rtde_lock.unlock();
  executing_ = false;
  set_driver_state(result.status.ok() || result.status.code == ErrorCode::preempted
                       ? DriverState::idle
                       : DriverState::faulted);
  return result;
}

void UrDriver::send_job_program(Job& job, bool resume) {
  int tag = next_tag_;
  if (tag == decode_progress(last_register_).tag) tag = tag % kMaxProgramTag + 1;
  next_tag_ = tag % kMaxProgramTag + 1;
  UrProgram program;
  program.first_segment = job.acked;
  program.tag = tag;
  program.resume = resume;
  program.tip = options_.studio.brush;
  program.host = links_->driver_address;
  program.port = links_->motion.port();
  job.messages = motion_messages(job.plan, program, options_.script);
  job.sent = 0;
  job.motion_accepted = false;
  links_->motion.close_peer();  // an earlier program's link, if it is still open
  detail::send_program(options_.host, options_.ports.secondary,
                       control_program(program, options_.script), options_.io_timeout);
  job.tag = tag;
  job.program_active = true;
  job.seen_running = false;
  job.program_sent = Clock::now();
}

void UrDriver::feed_motion(Job& job, const detail::RtdeSample& sample) {
  if (!job.program_active) return;
  detail::MotionLink& link = links_->motion;
  try {
    if (!link.connected()) {
      if (job.motion_accepted || !link.poll_accept(links_->controller_address)) return;
      job.motion_accepted = true;
    }
    // The consumed count is this program's once the progress register carries its tag (the
    // program zeroes the count before it writes the tag).
    const bool ours = decode_progress(sample.progress_register).tag == job.tag;
    const auto consumed =
        static_cast<std::size_t>(ours ? std::max(0, sample.consumed_register) : 0);
    const auto window = static_cast<std::size_t>(options_.script.window_messages);
    while (job.sent < job.messages.size() && job.sent < consumed + window) {
      link.send(to_wire(job.messages[job.sent]));
      ++job.sent;
    }
    link.flush();
  } catch (const LinkError&) {
    // The program closed its end (it halted, or was stopped): RTDE says which, and the job
    // loop reports it from there.
  }
}

ExecutionResult UrDriver::finish_completed(Job& job) {
  // The last segment is acknowledged before the program reads its end message and returns.
  const auto until = Clock::now() + options_.stop_confirm_timeout;
  while (Clock::now() < until) {
    try {
      const detail::RtdeSample s = links_->rtde.read_sample(options_.io_timeout);
      keep_alive(job);
      last_runtime_state_ = s.runtime_state;
      if (!program_alive(s.runtime_state)) {
        links_->motion.close_peer();
        job.result.status = Status::success();
        return job.result;
      }
      feed_motion(job, s);
    } catch (const LinkError&) {
      break;
    }
  }
  links_->motion.close_peer();
  const Status stopped = ensure_arm_stopped();
  if (!stopped.ok()) {
    job.result.motion_unconfirmed = true;
    job.result.status = Status{stopped.code, stopped.message + "; all " +
                                                 std::to_string(job.result.strokes_done.size()) +
                                                 " strokes are on the canvas"};
    return job.result;
  }
  job.result.status = Status::success();
  return job.result;
}

void UrDriver::follow_requests(Job& job, int runtime_state) {
  const auto now = Clock::now();
  const auto retry = std::chrono::milliseconds(100);
  if (runtime_state == detail::kPaused) pause_pending_ = false;
  if (runtime_state == detail::kPlaying) resume_pending_ = false;
  std::lock_guard lock(dashboard_mutex_);
  if (pause_pending_ && runtime_state == detail::kPlaying && now - job.last_pause_try > retry) {
    job.last_pause_try = now;
    links_->dashboard.command("pause", options_.io_timeout);
  }
  if (resume_pending_ && runtime_state == detail::kPaused && now - job.last_play_try > retry) {
    job.last_play_try = now;
    links_->dashboard.command("play", options_.io_timeout);
  }
}

Status UrDriver::reconnect(Job& job) {
  set_driver_state(DriverState::reconnecting);
  auto backoff = options_.initial_backoff;
  std::string last_error = "no attempt made";
  ErrorCode last_code = ErrorCode::connection_failed;
  for (int attempt = 1; attempt <= options_.reconnect_attempts; ++attempt) {
    const auto wake = Clock::now() + backoff;
    while (Clock::now() < wake) {
      if (stop_requested_) return error(ErrorCode::preempted, "stopped while reconnecting");
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    backoff = std::min(backoff * 2, options_.max_backoff);
    try {
      std::lock_guard lock(dashboard_mutex_);
      open_links();
      // Whatever the old program was doing, nothing of it may keep moving once we take over again.
      links_->dashboard.command("stop", options_.io_timeout);
    } catch (const LinkError& e) {
      last_error = e.what();
      last_code = e.code();
      continue;
    }
    job.program_active = false;
    job.awaiting_stopped = true;
    job.program_sent = Clock::now();
    job.result.reconnects++;
    set_driver_state(pause_requested_ ? DriverState::paused : DriverState::executing);
    return Status::success();
  }
  return error(last_code == ErrorCode::protocol_error ? ErrorCode::protocol_error
                                                      : ErrorCode::connection_failed,
               "link lost and not re-established after " +
                   std::to_string(options_.reconnect_attempts) +
                   " attempts; last error: " + last_error);
}

std::optional<Status> UrDriver::safety_after_stop() {
  const auto until = Clock::now() + std::chrono::milliseconds(300);
  while (Clock::now() < until) {
    try {
      const detail::RtdeSample s = links_->rtde.read_sample(options_.io_timeout);
      last_register_ = s.progress_register;
      if (auto failure = safety_failure(s.safety_mode)) return failure;
    } catch (const LinkError&) {
      return std::nullopt;  // the end is reported as it was seen; finish() confirms the stop
    }
  }
  return std::nullopt;
}

// The program's watchdog stops the arm when this stops: it is written from the loop that reads
// the controller, so a driver that hangs, dies or loses the link stops feeding it.
void UrDriver::keep_alive(Job& job) {
  const auto now = Clock::now();
  if (now - job.last_keepalive < std::chrono::milliseconds(20)) return;
  links_->rtde.write_keepalive(++job.keepalive, options_.io_timeout);
  job.last_keepalive = now;
}

void UrDriver::acknowledge(Job& job, std::int32_t progress_register) {
  const int n = static_cast<int>(job.plan.segments.size());
  const Progress p = decode_progress(progress_register);
  if (p.tag != job.tag || p.segments_done <= job.acked || p.segments_done > n) return;
  for (int k = job.acked; k < p.segments_done; ++k) {
    const int stroke = job.plan.segments[static_cast<std::size_t>(k)].stroke;
    if (stroke < 0) continue;
    job.result.strokes_done.push_back(stroke);
    if (job.callbacks->on_stroke_done) {
      job.callbacks->on_stroke_done(
          {stroke, static_cast<int>(job.result.strokes_done.size()), job.plan.stroke_count()});
    }
  }
  job.acked = p.segments_done;
}

ExecutionResult UrDriver::end_job(Job& job, Status s, std::chrono::milliseconds watch) {
  if (!s.ok()) {
    links_->motion.close_peer();
    const Status stopped = ensure_arm_stopped(watch);
    // What the program finished while it was being stopped is on the canvas too.
    if (job.tag > 0) acknowledge(job, last_register_);
    s.message +=
        "; " + std::to_string(job.result.strokes_done.size()) + " strokes are on the canvas";
    if (!stopped.ok()) {
      job.result.motion_unconfirmed = true;
      s.message = stopped.message + "; " + s.message;
    }
  }
  job.result.status = std::move(s);
  return job.result;
}

// The link's last failure, and how often it failed without the program getting further.
struct UrDriver::LinkLoss {
  bool lost = false;
  std::string error;
  ErrorCode code = ErrorCode::connection_failed;
  int acked_at_last = -1;
  int without_progress = 0;

  void record(const LinkError& e) {
    lost = true;
    error = e.what();
    code = e.code();
  }
};

std::optional<Status> UrDriver::recover_link(Job& job, LinkLoss& loss) {
  // A link that comes back but fails again before any progress is not worth reconnecting
  // forever.
  loss.without_progress = job.acked == loss.acked_at_last ? loss.without_progress + 1 : 1;
  loss.acked_at_last = job.acked;
  if (loss.without_progress > std::max(1, options_.reconnect_attempts)) {
    return error(loss.code, "the link keeps failing without progress (" +
                                std::to_string(loss.without_progress - 1) +
                                " reconnects): " + loss.error);
  }
  Status r = reconnect(job);
  if (!r.ok()) {
    return error(r.code, r.message + " (first failure: " + loss.error + ")");
  }
  loss.lost = false;
  return std::nullopt;
}

void UrDriver::publish_sample(Job& job, const detail::RtdeSample& s) {
  const int n = static_cast<int>(job.plan.segments.size());
  last_runtime_state_ = s.runtime_state;
  last_register_ = s.progress_register;
  acknowledge(job, s.progress_register);
  ArmState snapshot;
  {
    std::lock_guard lock(state_mutex_);
    apply_sample(s, state_);
    if (job.program_active && program_alive(s.runtime_state)) {
      state_.control_program.watchdog_armed = options_.script.watchdog_hz > 0.0;
      state_.control_program.keepalive_age_s =
          job.keepalive > 0
              ? std::chrono::duration<double>(Clock::now() - job.last_keepalive).count()
              : -1.0;
    }
    state_.completed_segments = job.acked;
    state_.stroke =
        job.acked < n ? job.plan.segments[static_cast<std::size_t>(job.acked)].stroke : -1;
    if (state_.driver_state == DriverState::executing && s.runtime_state == detail::kPaused) {
      state_.driver_state = DriverState::paused;
    } else if (state_.driver_state == DriverState::paused && s.runtime_state == detail::kPlaying) {
      state_.driver_state = DriverState::executing;
    }
    snapshot = state_;
  }
  if (job.callbacks->on_state) job.callbacks->on_state(snapshot);
}

std::optional<std::pair<Status, std::chrono::milliseconds>> UrDriver::program_verdict(
    Job& job, const detail::RtdeSample& s) {
  using Verdict = std::pair<Status, std::chrono::milliseconds>;
  const std::chrono::milliseconds no_watch(0);
  const int n = static_cast<int>(job.plan.segments.size());
  if (job.awaiting_stopped) {
    if (s.runtime_state == detail::kStopped) {
      job.awaiting_stopped = false;
    } else if (Clock::now() - job.program_sent > options_.program_start_timeout) {
      return Verdict{error(ErrorCode::controller_error,
                           "after reconnecting, the old program did not stop within " +
                               std::to_string(options_.program_start_timeout.count()) + " ms"),
                     no_watch};
    }
    return std::nullopt;
  }
  if (!job.program_active) return std::nullopt;
  // Its tag in the progress register: it ran, even if it ended between two samples.
  if (decode_progress(s.progress_register).tag == job.tag) job.seen_running = true;
  if (program_alive(s.runtime_state)) {
    job.seen_running = true;
  } else if (job.seen_running && s.runtime_state == detail::kStopped) {
    // A safety stop may reach RTDE a few samples after the program's end: name it if it does.
    if (auto failure = safety_after_stop()) return Verdict{*failure, no_watch};
    std::string why = "the controller stopped the program after " + std::to_string(job.acked) +
                      " of " + std::to_string(n) + " segments";
    if (!job.motion_accepted) {
      why += "; it never connected back to " + motion_endpoint() +
             " for its moves (can the arm reach that address and port?)";
    }
    if (!links_->rtde.last_message().empty())
      why += " (last controller message: " + links_->rtde.last_message() + ")";
    return Verdict{error(ErrorCode::controller_error, why), no_watch};
  } else if (!job.seen_running &&
             Clock::now() - job.program_sent > options_.program_start_timeout) {
    // It may still start (a long program compiles first): watch as long again, and stop it.
    return Verdict{error(ErrorCode::controller_error,
                         "the program did not start within " +
                             std::to_string(options_.program_start_timeout.count()) +
                             " ms (is the arm in remote control mode?)"),
                   options_.program_start_timeout};
  }
  return std::nullopt;
}

ExecutionResult UrDriver::run_job(Job& job) {
  const int n = static_cast<int>(job.plan.segments.size());
  if (n == 0) return end_job(job, Status::success());
  LinkLoss loss;
  try {
    send_job_program(job, false);
  } catch (const LinkError& e) {
    loss.record(e);
  }
  for (;;) {
    if (stop_requested_) {
      return end_job(job, error(ErrorCode::preempted, "stopped"));
    }
    detail::RtdeSample s;
    if (!loss.lost) {
      try {
        if (!job.program_active && !job.awaiting_stopped && !pause_requested_)
          send_job_program(job, true);
        s = links_->rtde.read_sample(options_.io_timeout);
        keep_alive(job);
        feed_motion(job, s);
        follow_requests(job, s.runtime_state);
      } catch (const LinkError& e) {
        loss.record(e);
      }
    }
    if (loss.lost) {
      if (stop_requested_) continue;
      if (auto failure = recover_link(job, loss)) return end_job(job, *failure);
      continue;
    }
    publish_sample(job, s);
    if (job.acked == n) return finish_completed(job);
    if (auto failure = safety_failure(s.safety_mode)) return end_job(job, *failure);
    if (stop_requested_) continue;  // our own stop: the program ending is expected, not an error
    if (auto verdict = program_verdict(job, s)) {
      return end_job(job, verdict->first, verdict->second);
    }
  }
}

}  // namespace easel::robot
