// GrblDriver's job: the plan as G-code streamed by character counting, acknowledgements, status
// reports, pause/stop confirmation and what a lost link leaves behind.

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <thread>

#include "easel/robot/grbl_driver.hpp"
#include "grbl_driver_detail.hpp"
#include "grbl_link.hpp"

namespace easel::robot {

using detail::LinkError;
using grbl::MessageKind;
using Clock = std::chrono::steady_clock;
using Millis = std::chrono::milliseconds;

namespace {

std::string position_text(const std::optional<Eigen::Vector3d>& p) {
  if (!p) {
    return "an unknown position";
  }
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "X%.3f Y%.3f Z%.3f", p->x(), p->y(), p->z());
  return buffer;
}

std::string state_text(const grbl::Status& s) {
  std::string text = grbl::to_string(s.state);
  if (s.substate >= 0) {
    text.append(":").append(std::to_string(s.substate));
  }
  return text;
}

}  // namespace

struct GrblDriver::Job {
  explicit Job(std::size_t rx_bytes) : window(rx_bytes) {}
  ExecutionPlan plan;
  std::vector<grbl::GcodeLine> lines;
  std::size_t next = 0;      ///< the next line to send
  std::size_t answered = 0;  ///< lines answered with ok
  grbl::StreamWindow window;
  const ExecuteCallbacks* callbacks = nullptr;
  ExecutionResult result;
  int acked = 0;  ///< segments the machine has finished
  int strokes_total = 0;
  Clock::time_point next_query{};
  Clock::time_point last_report{};
};

namespace detail {

std::string grbl_safety(const grbl::Status& report) {
  std::string text = report.state == grbl::State::alarm  ? "alarm"
                     : report.state == grbl::State::door ? "door"
                                                         : "normal";
  if (!report.pins.empty()) {
    text += ", pins " + report.pins;
  }
  return text;
}

std::string grbl_program_state(const grbl::Status& report) {
  switch (report.state) {
    case grbl::State::run:
    case grbl::State::jog:
    case grbl::State::home:
      return "playing";
    case grbl::State::hold:
      return report.substate == 0 ? "paused" : "pausing";
    case grbl::State::door:
      return "paused";
    case grbl::State::idle:
    case grbl::State::alarm:
    case grbl::State::check:
    case grbl::State::sleep:
      return "stopped";
  }
  return "unknown";
}

}  // namespace detail

ExecutionResult GrblDriver::execute(const planning::Trajectory& trajectory,
                                    const ExecuteCallbacks& callbacks) {
  ExecutionResult refused;
  if (!connected_ || !link_->is_open()) {
    refused.status = {ErrorCode::not_connected, "execute: connect() first"};
    return refused;
  }
  if (executing_.exchange(true)) {
    refused.status = {ErrorCode::invalid_goal, "execute: another job is running"};
    return refused;
  }
  stop_requested_ = false;
  pause_requested_ = false;
  Job job(options_.rx_buffer_bytes);
  job.callbacks = &callbacks;
  try {
    // A gantry cannot turn its brush: the canvas and the containers are approached down -Z.
    if (std::string down = fixed_brush_problem(options_.studio, -Eigen::Vector3d::UnitZ());
        !down.empty()) {
      throw std::invalid_argument(down);
    }
    job.plan = build_execution_plan(trajectory, options_.studio, options_.plan);
    if (options_.travel != GrblTravel::unchecked) {
      const auto limits = grbl::travel_limits(settings(), options_.travel == GrblTravel::positive);
      if (std::string outside = grbl::check_travel(job.plan, limits); !outside.empty()) {
        throw std::invalid_argument(outside);
      }
    }
  } catch (const std::invalid_argument& e) {
    executing_ = false;
    refused.status = {ErrorCode::invalid_goal, e.what()};
    return refused;
  }
  ExecutionResult result;
  try {
    reader_->clear();
    const grbl::Status start = wait_status(options_.io_timeout);
    if (start.state != grbl::State::idle) {
      executing_ = false;
      refused.status = {ErrorCode::controller_error,
                        "execute: GRBL is " + state_text(start) + ", not Idle"};
      return refused;
    }
    job.lines = grbl::plan_gcode(job.plan, options_.gcode, 0, positions_.machine_position(start));
    job.strokes_total = job.plan.stroke_count();
    set_driver_state(DriverState::executing);
    accept_requests(true);
    result = run_job(job);
  } catch (const std::invalid_argument& e) {
    result.status = {ErrorCode::invalid_goal, e.what()};
  } catch (const LinkError& e) {
    result.status = {e.code(), e.what()};
  }
  accept_requests(false);
  executing_ = false;
  return result;
}

void GrblDriver::stream_lines(Job& job) {
  while (job.next < job.lines.size()) {
    const std::string& text = job.lines[job.next].text;
    if (!job.window.fits(text.size() + 1)) {
      return;
    }
    write(text + "\n");
    job.window.sent(text.size() + 1, static_cast<int>(job.next));
    ++job.next;
  }
}

void GrblDriver::poll_status(Job& job) {
  const auto now = Clock::now();
  if (now - job.last_report > options_.io_timeout) {
    throw LinkError(ErrorCode::timeout, link_->peer() + ": no status report for " +
                                            std::to_string(options_.io_timeout.count()) + " ms");
  }
  if (now < job.next_query) {
    return;
  }
  write(std::string(1, grbl::kStatusQuery));
  // Faster while a hold is asked for and not yet complete, so that it is confirmed quickly.
  const auto last = last_status();
  const bool confirming = pause_requested_ && (!last || !last->at_rest());
  job.next_query = now + (confirming ? options_.confirm_interval : options_.status_interval);
}

void GrblDriver::acknowledge_line(Job& job) {
  const std::optional<int> tag = job.window.answered();
  if (!tag) {
    throw LinkError(ErrorCode::protocol_error,
                    link_->peer() + ": an 'ok' for a line that was never sent");
  }
  ++job.answered;
  const grbl::GcodeLine& line = job.lines[static_cast<std::size_t>(*tag)];
  if (!line.completes_segment) {
    return;
  }
  job.acked = line.segment + 1;
  const int stroke = job.plan.segments[static_cast<std::size_t>(line.segment)].stroke;
  if (stroke < 0) {
    return;
  }
  job.result.strokes_done.push_back(stroke);
  if (job.callbacks->on_stroke_done) {
    job.callbacks->on_stroke_done(
        {stroke, static_cast<int>(job.result.strokes_done.size()), job.strokes_total});
  }
}

bool GrblDriver::handle_job_line(Job& job, const std::string& line) {
  const grbl::Message m = grbl::classify(line);
  const std::string where = " after " + std::to_string(job.acked) + " of " +
                            std::to_string(job.plan.segments.size()) + " segments";
  switch (m.kind) {
    case MessageKind::ok:
      acknowledge_line(job);
      return true;
    case MessageKind::error: {
      const auto tag = job.window.answered();
      const std::string text = tag ? job.lines[static_cast<std::size_t>(*tag)].text : "?";
      job.result = end_job(
          job, {ErrorCode::controller_error,
                "GRBL refused line '" + text + "': " + grbl::describe_error(m.code) + where});
      return false;
    }
    case MessageKind::alarm: {
      const ErrorCode code =
          m.code == 1 || m.code == 2 ? ErrorCode::protective_stop : ErrorCode::controller_error;
      job.result = end_job(job, {code, "GRBL raised " + grbl::describe_alarm(m.code) + where +
                                           "; it holds everything until homed ($H) or "
                                           "unlocked ($X: unlock=1)"});
      return false;
    }
    case MessageKind::welcome:
      job.result =
          end_job(job, {ErrorCode::controller_error,
                        "GRBL reset during the job (it greeted again: '" + line + "')" + where});
      return false;
    case MessageKind::status: {
      grbl::StatusParse parsed = grbl::parse_status(line);
      if (!parsed.status) {
        throw LinkError(ErrorCode::protocol_error, link_->peer() + ": " + parsed.error);
      }
      job.last_report = Clock::now();
      const grbl::Status& s = *parsed.status;
      const std::size_t seg = static_cast<std::size_t>(job.acked);
      const int stroke = seg < job.plan.segments.size() ? job.plan.segments[seg].stroke : -1;
      record_status(s, stroke, job.acked);
      // Paused once the machine is at rest in its hold (Hold:0, or a door it stopped for).
      const bool held = s.at_rest() && s.state != grbl::State::idle;
      set_driver_state(held ? DriverState::paused : DriverState::executing);
      if (job.callbacks->on_state) {
        job.callbacks->on_state(state());
      }
      return true;
    }
    default:
      return true;  // [MSG:…] and other push messages do not count for the stream
  }
}

ExecutionResult GrblDriver::run_job(Job& job) {
  job.last_report = Clock::now();
  job.next_query = Clock::now();
  while (true) {
    if (stop_requested_) {
      return end_job(
          job, {ErrorCode::preempted, "stopped after " + std::to_string(job.acked) + " of " +
                                          std::to_string(job.plan.segments.size()) + " segments"});
    }
    try {
      stream_lines(job);
      poll_status(job);
      for (const std::string& line : read_lines(Millis(5))) {
        if (!handle_job_line(job, line)) {
          return job.result;
        }
      }
    } catch (const LinkError& e) {
      if (e.code() == ErrorCode::protocol_error) {
        return end_job(job, {ErrorCode::protocol_error, e.what()});
      }
      return after_link_loss(job, e.what());
    }
    if (job.answered == job.lines.size()) {
      return finish_job(job);
    }
  }
}

ExecutionResult GrblDriver::finish_job(Job& job) {
  // The last line is the dwell that ends the last segment: every motion has finished.
  accept_requests(false);
  try {
    // One more report, so that state() has where the job ended.
    grbl::Status last = wait_status(options_.io_timeout);
    // A pause that came as the job ended (its `!` may be picked up after this report): nothing
    // is left to hold, so cycle start releases it (`~` on an Idle machine does nothing).
    const auto until = Clock::now() + options_.stop_confirm_timeout;
    if (pause_requested_ || last.state == grbl::State::hold) {
      // One `~` is enough: the `!` went before it on the same stream, and a hold still
      // decelerating resumes once complete. A machine still held is refused by the next job.
      write(std::string(1, grbl::kCycleStart));
      do {
        std::this_thread::sleep_for(options_.confirm_interval);
        last = wait_status(options_.io_timeout);
      } while (last.state == grbl::State::hold && Clock::now() < until);
    }
    record_status(last, -1, job.acked);
  } catch (const LinkError&) {
    // Painted and acknowledged; the next job's first report finds the link's state.
  }
  set_driver_state(DriverState::idle);
  job.result.status = Status::success();
  return job.result;
}

Status GrblDriver::hold_and_reset(bool reset) {
  const auto until = Clock::now() + options_.stop_confirm_timeout;
  const auto left = [&] {
    return std::max(Millis(1), std::chrono::duration_cast<Millis>(until - Clock::now()));
  };
  std::string seen = "no status report";
  try {
    write(std::string(1, grbl::kFeedHold));
    grbl::Status s = wait_status(left());
    while (!s.at_rest() && s.state != grbl::State::alarm && Clock::now() < until) {
      std::this_thread::sleep_for(options_.confirm_interval);
      s = wait_status(left());
    }
    seen = state_text(s);
    if (!s.at_rest() && s.state != grbl::State::alarm) {
      throw LinkError(ErrorCode::timeout, seen);
    }
    if (reset && s.state != grbl::State::alarm) {
      // At rest, a soft reset flushes the queued lines and keeps the position (no alarm).
      write(std::string(1, grbl::kSoftReset));
      // A report already on its way when the reset went out still shows the hold: poll until
      // the reset's own state (Idle) or the deadline, as for the hold.
      const auto reset_done = [](const grbl::Status& st) {
        return st.state == grbl::State::idle || st.state == grbl::State::alarm;
      };
      do {
        std::this_thread::sleep_for(options_.confirm_interval);
        s = wait_status(left());
      } while (!reset_done(s) && Clock::now() < until);
      seen = state_text(s);
      if (!reset_done(s)) {
        throw LinkError(ErrorCode::timeout, seen);
      }
    }
  } catch (const LinkError& e) {
    return {ErrorCode::controller_error,
            "the arm may still be moving: check the machine (GRBL did not report Idle or a "
            "finished hold within " +
                std::to_string(options_.stop_confirm_timeout.count()) +
                " ms of a feed hold: " + e.what() + ")"};
  }
  return {ErrorCode::successful, "confirmed " + seen + " at " +
                                     position_text(positions_.machine_position(*last_status()))};
}

ExecutionResult GrblDriver::end_job(Job& job, const Status& status) {
  accept_requests(false);  // hold_and_reset's own `!` and reset come last
  const Status confirmed = hold_and_reset(true);
  job.result.status = status;
  if (!confirmed.ok()) {
    job.result.motion_unconfirmed = true;
    job.result.status.message = confirmed.message + "; " + status.message;
    set_driver_state(DriverState::faulted);
    return job.result;
  }
  job.result.status.message += " (" + confirmed.message + ")";
  set_driver_state(status.code == ErrorCode::preempted ? DriverState::idle : DriverState::faulted);
  return job.result;
}

ExecutionResult GrblDriver::after_link_loss(Job& job, const std::string& why) {
  accept_requests(false);  // no writes from other threads while the link is reopened
  set_driver_state(DriverState::reconnecting);
  link_->close();
  const std::string lost = "the link to GRBL was lost after " + std::to_string(job.acked) + " of " +
                           std::to_string(job.plan.segments.size()) + " segments (" + why + ")";
  Millis backoff = options_.reconnect_backoff;
  for (int attempt = 0; attempt < options_.reconnect_attempts; ++attempt) {
    std::this_thread::sleep_for(backoff);
    backoff *= 2;
    try {
      open_link();
      // Hold first, look after: a bridge's controller runs what it had queued meanwhile.
      const Status held = hold_and_reset(false);
      if (!held.ok()) {
        link_->close();  // accepted and dropped (still down), or silent: try again
        continue;
      }
      ++job.result.reconnects;
      job.result.status = {ErrorCode::connection_failed,
                           lost +
                               "; reconnected and put the machine in feed hold: " + held.message +
                               ". The rest of the job was not painted; connect() again resets "
                               "the hold and flushes what is queued"};
      set_driver_state(DriverState::faulted);
      return job.result;
    } catch (const LinkError&) {
      link_->close();
    }
  }
  job.result.status = {ErrorCode::connection_failed,
                       "the arm may still be moving: check the machine (" + lost +
                           ", and it could not be re-established to hold the machine: it runs "
                           "what it had queued, up to " +
                           std::to_string(options_.rx_buffer_bytes) +
                           " bytes of G-code and its planner's moves)"};
  job.result.motion_unconfirmed = true;
  set_driver_state(DriverState::faulted);
  return job.result;
}

}  // namespace easel::robot
