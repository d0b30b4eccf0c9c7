#include "easel/robot/ur_driver.hpp"

#include <chrono>
#include <stdexcept>
#include <thread>

#include "ur_links.hpp"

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
  switch (safety_mode) {
    case detail::kProtectiveStop:
      return error(ErrorCode::protective_stop,
                   "protective stop (collision or limit); clear it on the "
                   "pendant, then resume the job from the last finished stroke");
    case detail::kSafeguardStop:
      return error(ErrorCode::protective_stop, "safeguard stop (safety input opened)");
    case detail::kSystemEmergencyStop:
      return error(ErrorCode::emergency_stop, "system emergency stop");
    case detail::kRobotEmergencyStop:
      return error(ErrorCode::emergency_stop, "robot emergency stop pressed");
    case detail::kViolation:
      return error(ErrorCode::controller_error, "safety violation");
    case detail::kFault:
      return error(ErrorCode::controller_error, "safety fault");
    default:
      return std::nullopt;
  }
}

std::string safety_name(int safety_mode) {
  switch (safety_mode) {
    case detail::kSafetyNormal:
      return "normal";
    case detail::kSafetyReduced:
      return "reduced";
    case detail::kProtectiveStop:
      return "protective_stop";
    case detail::kRecovery:
      return "recovery";
    case detail::kSafeguardStop:
      return "safeguard_stop";
    case detail::kSystemEmergencyStop:
      return "system_emergency_stop";
    case detail::kRobotEmergencyStop:
      return "robot_emergency_stop";
    case detail::kViolation:
      return "violation";
    case detail::kFault:
      return "fault";
    default:
      return "unknown (" + std::to_string(safety_mode) + ")";
  }
}

void apply_sample(const detail::RtdeSample& s, ArmState& state) {
  state.joints_rad.assign(s.q.begin(), s.q.end());
  state.tool_position_mm = Eigen::Vector3d(s.tcp_pose[0], s.tcp_pose[1], s.tcp_pose[2]) * 1000.0;
  state.tool_rotation_vector = Eigen::Vector3d(s.tcp_pose[3], s.tcp_pose[4], s.tcp_pose[5]);
  state.wrench = s.tcp_force;
  state.controller_time_s = s.timestamp_s;
  state.safety_status = safety_name(s.safety_mode);
}

}  // namespace

struct UrDriver::Links {
  detail::DashboardLink dashboard;
  detail::RtdeLink rtde;
  bool connected = false;
};

struct UrDriver::Job {
  ExecutionPlan plan;
  const ExecuteCallbacks* callbacks = nullptr;
  ExecutionResult result;
  int acked = 0;  ///< segments the controller has acknowledged
  int tag = 0;
  bool program_active = false;  ///< a program of ours is (or should be) on the controller
  bool seen_running = false;
  bool awaiting_stopped = false;  ///< after a reconnect: wait until the old program is surely gone
  Clock::time_point program_sent{};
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

void UrDriver::open_links() {
  links_->connected = false;
  links_->dashboard.close();
  links_->rtde.close();
  links_->dashboard.connect(options_.host, options_.ports.dashboard, options_.io_timeout);
  links_->rtde.connect(options_.host, options_.ports.rtde, options_.io_timeout,
                       options_.rtde_frequency_hz, options_.script.progress_register);
  const auto sample = links_->rtde.read_sample(options_.io_timeout);
  last_register_ = sample.progress_register;
  last_runtime_state_ = sample.runtime_state;
  {
    std::lock_guard lock(state_mutex_);
    apply_sample(sample, state_);
  }
  links_->connected = true;
}

Status UrDriver::refresh_state() {
  if (executing_) return Status::success();  // the job loop keeps state() live
  std::lock_guard lock(dashboard_mutex_);
  if (!links_->connected) return error(ErrorCode::not_connected, "refresh_state: connect() first");
  try {
    links_->rtde.close();
    links_->rtde.connect(options_.host, options_.ports.rtde, options_.io_timeout,
                         options_.rtde_frequency_hz, options_.script.progress_register);
    const auto sample = links_->rtde.read_sample(options_.io_timeout);
    last_register_ = sample.progress_register;
    last_runtime_state_ = sample.runtime_state;
    std::lock_guard state_lock(state_mutex_);
    apply_sample(sample, state_);
  } catch (const LinkError& e) {
    return error(e.code(), e.what());
  }
  return Status::success();
}

Status UrDriver::check_robot_ready() {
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
  std::lock_guard lock(dashboard_mutex_);
  try {
    open_links();
    if (Status ready = check_robot_ready(); !ready.ok()) {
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
  return Status::success();
}

void UrDriver::disconnect() {
  if (executing_) stop();
  // execute() notices the stop within one RTDE sample; wait for it so the links are ours to close.
  for (int i = 0; i < 500 && executing_; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::lock_guard lock(dashboard_mutex_);
  links_->dashboard.close();
  links_->rtde.close();
  links_->connected = false;
  set_driver_state(DriverState::disconnected);
}

void UrDriver::best_effort_stop() {
  std::lock_guard lock(dashboard_mutex_);
  try {
    if (links_->dashboard.is_open()) links_->dashboard.command("stop", options_.io_timeout);
  } catch (const LinkError&) {
    // The job ends either way; the arm's own safety or the lost link has already stopped it.
  }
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
  std::lock_guard lock(dashboard_mutex_);
  if (!links_->dashboard.is_open()) return Status::success();
  try {
    links_->dashboard.command_expect("stop", "Stopped", options_.io_timeout);
  } catch (const LinkError& e) {
    return error(e.code(), e.what());
  }
  return Status::success();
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
  set_driver_state(DriverState::executing);
  ExecutionResult result = run_job(job);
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
  const std::string script = generate_urscript(job.plan, program, options_.script);
  detail::send_program(options_.host, options_.ports.secondary, script, options_.io_timeout);
  job.tag = tag;
  job.program_active = true;
  job.seen_running = false;
  job.program_sent = Clock::now();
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

ExecutionResult UrDriver::run_job(Job& job) {
  const int n = static_cast<int>(job.plan.segments.size());
  auto finish = [&](Status s) {
    job.result.status = std::move(s);
    return job.result;
  };
  if (n == 0) return finish(Status::success());
  bool link_ok = true;
  std::string link_error;
  ErrorCode link_code = ErrorCode::connection_failed;
  int acked_at_last_loss = -1;
  int losses_without_progress = 0;
  try {
    send_job_program(job, false);
  } catch (const LinkError& e) {
    link_ok = false;
    link_error = e.what();
    link_code = e.code();
  }
  for (;;) {
    if (stop_requested_) {
      best_effort_stop();
      return finish(
          error(ErrorCode::preempted,
                "stopped after " + std::to_string(job.result.strokes_done.size()) + " strokes"));
    }
    detail::RtdeSample s;
    if (link_ok) {
      try {
        if (!job.program_active && !job.awaiting_stopped && !pause_requested_)
          send_job_program(job, true);
        s = links_->rtde.read_sample(options_.io_timeout);
        follow_requests(job, s.runtime_state);
      } catch (const LinkError& e) {
        link_ok = false;
        link_error = e.what();
        link_code = e.code();
      }
    }
    if (!link_ok) {
      if (stop_requested_) continue;
      // A link that comes back but fails again before any progress is not worth reconnecting
      // forever.
      losses_without_progress = job.acked == acked_at_last_loss ? losses_without_progress + 1 : 1;
      acked_at_last_loss = job.acked;
      if (losses_without_progress > std::max(1, options_.reconnect_attempts)) {
        return finish(error(link_code, "the link keeps failing without progress (" +
                                           std::to_string(losses_without_progress - 1) +
                                           " reconnects): " + link_error));
      }
      Status r = reconnect(job);
      if (!r.ok()) {
        return finish(error(r.code, r.message + " (first failure: " + link_error + ")"));
      }
      link_ok = true;
      continue;
    }

    last_runtime_state_ = s.runtime_state;
    last_register_ = s.progress_register;
    const Progress p = decode_progress(s.progress_register);
    if (p.tag == job.tag && p.segments_done > job.acked && p.segments_done <= n) {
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
    ArmState snapshot;
    {
      std::lock_guard lock(state_mutex_);
      apply_sample(s, state_);
      state_.completed_segments = job.acked;
      state_.stroke =
          job.acked < n ? job.plan.segments[static_cast<std::size_t>(job.acked)].stroke : -1;
      if (state_.driver_state == DriverState::executing && s.runtime_state == detail::kPaused) {
        state_.driver_state = DriverState::paused;
      } else if (state_.driver_state == DriverState::paused &&
                 s.runtime_state == detail::kPlaying) {
        state_.driver_state = DriverState::executing;
      }
      snapshot = state_;
    }
    if (job.callbacks->on_state) job.callbacks->on_state(snapshot);
    if (job.acked == n) return finish(Status::success());

    if (auto failure = safety_failure(s.safety_mode)) {
      best_effort_stop();
      failure->message +=
          "; " + std::to_string(job.result.strokes_done.size()) + " strokes are on the canvas";
      return finish(*failure);
    }
    if (stop_requested_) continue;  // our own stop: the program ending is expected, not an error
    if (job.awaiting_stopped) {
      if (s.runtime_state == detail::kStopped) {
        job.awaiting_stopped = false;
      } else if (Clock::now() - job.program_sent > options_.program_start_timeout) {
        return finish(error(ErrorCode::controller_error,
                            "after reconnecting, the old program did not stop within " +
                                std::to_string(options_.program_start_timeout.count()) + " ms"));
      }
      continue;
    }
    if (!job.program_active) continue;
    if (program_alive(s.runtime_state)) {
      job.seen_running = true;
    } else if (job.seen_running && s.runtime_state == detail::kStopped) {
      std::string why = "the controller stopped the program after " + std::to_string(job.acked) +
                        " of " + std::to_string(n) + " segments";
      if (!links_->rtde.last_message().empty())
        why += " (last controller message: " + links_->rtde.last_message() + ")";
      return finish(error(ErrorCode::controller_error, why));
    } else if (!job.seen_running &&
               Clock::now() - job.program_sent > options_.program_start_timeout) {
      return finish(error(ErrorCode::controller_error,
                          "the program did not start within " +
                              std::to_string(options_.program_start_timeout.count()) +
                              " ms (is the arm in remote control mode?)"));
    }
  }
}

}  // namespace easel::robot
