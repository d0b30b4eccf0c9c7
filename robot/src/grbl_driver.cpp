// GrblDriver: options, the link, connect (status, alarm, settings, homing), pause/resume/stop
// requests and state. The job loop is in grbl_driver_job.cpp.

#include "easel/robot/grbl_driver.hpp"

#include <cmath>
#include <stdexcept>

#include "grbl_driver_detail.hpp"
#include "grbl_link.hpp"

namespace easel::robot {

using detail::LinkError;
using grbl::MessageKind;
using Clock = std::chrono::steady_clock;

void validate(const GrblDriverOptions& o) {
  auto positive = [](std::chrono::milliseconds d, const char* name) {
    if (d.count() <= 0) {
      throw std::invalid_argument(std::string("GrblDriverOptions.") + name + " must be > 0 ms");
    }
  };
  if (o.host.empty() == o.device.empty()) {
    throw std::invalid_argument(
        "GrblDriverOptions: give either host (TCP) or device (serial), not both or neither");
  }
  if (!o.host.empty() && o.port == 0) {
    throw std::invalid_argument("GrblDriverOptions.port must be set for a TCP link");
  }
  (void)detail::serial_speed(o.baud);
  positive(o.io_timeout, "io_timeout");
  positive(o.connect_timeout, "connect_timeout");
  positive(o.status_interval, "status_interval");
  positive(o.confirm_interval, "confirm_interval");
  positive(o.stop_confirm_timeout, "stop_confirm_timeout");
  positive(o.homing_timeout, "homing_timeout");
  positive(o.reconnect_backoff, "reconnect_backoff");
  if (o.rx_buffer_bytes < grbl::kMaxLineChars + 1 || o.rx_buffer_bytes > 4096) {
    throw std::invalid_argument("GrblDriverOptions.rx_buffer_bytes must be in [80, 4096]");
  }
  if (!(o.max_step_mm > 0.0)) {
    throw std::invalid_argument("GrblDriverOptions.max_step_mm must be > 0");
  }
  if (o.reconnect_attempts < 0 || o.reconnect_attempts > 100) {
    throw std::invalid_argument("GrblDriverOptions.reconnect_attempts must be in [0, 100]");
  }
  grbl::validate(o.gcode);
}

GrblDriver::GrblDriver(GrblDriverOptions options)
    : options_(std::move(options)),
      link_(std::make_unique<detail::GrblLink>()),
      reader_(std::make_unique<grbl::LineReader>()),
      capabilities_(options_.capabilities) {
  validate(options_);
}

GrblDriver::~GrblDriver() {
  disconnect();
}

void GrblDriver::set_driver_state(DriverState s) {
  std::lock_guard lock(state_mutex_);
  state_.driver_state = s;
}

ArmState GrblDriver::state() const {
  std::lock_guard lock(state_mutex_);
  return state_;
}

Capabilities GrblDriver::capabilities() const {
  std::lock_guard lock(state_mutex_);
  return capabilities_;
}

grbl::Settings GrblDriver::settings() const {
  std::lock_guard lock(state_mutex_);
  return settings_;
}

std::optional<grbl::Status> GrblDriver::last_status() const {
  std::lock_guard lock(state_mutex_);
  return last_status_;
}

void GrblDriver::open_link() {
  reader_->clear();
  if (!options_.host.empty()) {
    link_->open_tcp(options_.host, options_.port, options_.io_timeout);
  } else {
    link_->open_serial(options_.device, options_.baud);
  }
}

std::vector<std::string> GrblDriver::read_lines(std::chrono::milliseconds timeout) {
  const std::string bytes = link_->read_some(timeout);
  auto lines = reader_->feed(bytes);
  if (reader_->overlong()) {
    link_->close();
    throw LinkError(ErrorCode::protocol_error,
                    link_->peer() + ": a line longer than 512 bytes: not GRBL's protocol");
  }
  return lines;
}

void GrblDriver::write(std::string_view bytes) {
  link_->write(bytes, options_.io_timeout);
}

grbl::Status GrblDriver::wait_status(std::chrono::milliseconds timeout, int* alarm) {
  const auto until = Clock::now() + timeout;
  auto next_query = Clock::now();
  while (Clock::now() < until) {
    if (Clock::now() >= next_query) {
      write(std::string(1, grbl::kStatusQuery));
      next_query = Clock::now() + std::chrono::milliseconds(250);
    }
    for (const std::string& line : read_lines(std::chrono::milliseconds(20))) {
      const grbl::Message m = grbl::classify(line);
      if (m.kind == MessageKind::alarm && alarm != nullptr) {
        *alarm = m.code;
      }
      if (m.kind != MessageKind::status) {
        continue;
      }
      grbl::StatusParse parsed = grbl::parse_status(line);
      if (!parsed.status) {
        throw LinkError(ErrorCode::protocol_error,
                        link_->peer() + ": " + parsed.error +
                            " (not a GRBL 1.1 report: GRBL 0.9 and older report differently)");
      }
      record_status(*parsed.status, -1, state().completed_segments);
      return *parsed.status;
    }
  }
  throw LinkError(ErrorCode::timeout, link_->peer() + ": no status report within " +
                                          std::to_string(timeout.count()) +
                                          " ms of '?' (is it GRBL, at that baud rate?)");
}

std::vector<std::string> GrblDriver::command(const std::string& line,
                                             std::chrono::milliseconds timeout) {
  write(line + "\n");
  std::vector<std::string> pushed;
  const auto until = Clock::now() + timeout;
  while (Clock::now() < until) {
    for (const std::string& reply : read_lines(std::chrono::milliseconds(50))) {
      const grbl::Message m = grbl::classify(reply);
      if (m.kind == MessageKind::ok) {
        return pushed;
      }
      if (m.kind == MessageKind::error) {
        throw LinkError(ErrorCode::controller_error,
                        "GRBL refused '" + line + "': " + grbl::describe_error(m.code));
      }
      if (m.kind == MessageKind::alarm) {
        throw LinkError(ErrorCode::controller_error,
                        "GRBL raised an alarm on '" + line + "': " + grbl::describe_alarm(m.code));
      }
      if (m.kind == MessageKind::status) {
        if (auto parsed = grbl::parse_status(reply); parsed.status) {
          record_status(*parsed.status, -1, state().completed_segments);
        }
        continue;
      }
      pushed.push_back(reply);
    }
  }
  throw LinkError(ErrorCode::timeout, link_->peer() + ": no 'ok' for '" + line + "' within " +
                                          std::to_string(timeout.count()) + " ms");
}

void GrblDriver::record_status(const grbl::Status& report, int stroke, int segments_done) {
  const auto position = positions_.machine_position(report);
  std::lock_guard lock(state_mutex_);
  last_status_ = report;
  if (position) {
    state_.tool_position_mm = *position;
  }
  state_.tool_rotation_vector = Eigen::Vector3d(M_PI, 0.0, 0.0);  // a gantry's brush points down
  state_.stroke = stroke;
  state_.completed_segments = segments_done;
  state_.safety_status = detail::grbl_safety(report);
  state_.control_program.state = detail::grbl_program_state(report);
  state_.control_program.watchdog_armed = false;
  state_.control_program.keepalive_age_s = -1.0;
}

Status GrblDriver::connect() {
  disconnect();
  try {
    open_link();
    if (Status ready = prepare_machine(); !ready.ok()) {
      link_->close();
      set_driver_state(DriverState::faulted);
      return ready;
    }
  } catch (const LinkError& e) {
    link_->close();
    set_driver_state(DriverState::disconnected);
    return {e.code(), e.what()};
  }
  connected_ = true;
  set_driver_state(DriverState::idle);
  return Status::success();
}

Status GrblDriver::prepare_machine() {
  int alarm = 0;
  grbl::Status s = wait_status(options_.connect_timeout, &alarm);
  if (s.state == grbl::State::door) {
    return {ErrorCode::controller_error,
            "GRBL reports its safety door open (Door:" + std::to_string(s.substate) +
                "): close it, then connect"};
  }
  if (s.state == grbl::State::hold) {
    // A job that lost its link left the machine held with lines queued: flush them.
    if (Status reset = hold_and_reset(true); !reset.ok()) {
      return reset;
    }
    s = *last_status();
  }
  if (s.state == grbl::State::alarm) {
    const std::string why = alarm > 0 ? " (" + grbl::describe_alarm(alarm) + ")" : "";
    if (options_.unlock) {
      command("$X", options_.io_timeout);
    } else if (!options_.home) {
      return {ErrorCode::controller_error,
              "GRBL is in alarm" + why +
                  ": home it (home=1, with $22=1) or, once the cause is dealt with, unlock it "
                  "(unlock=1 sends $X)"};
    }
  } else if (s.state != grbl::State::idle) {
    return {ErrorCode::controller_error,
            "GRBL is busy (" + grbl::to_string(s.state) + "): wait for it to finish, then connect"};
  }
  if (Status checked = read_and_check_settings(); !checked.ok()) {
    return checked;
  }
  if (options_.home) {
    command("$H", options_.homing_timeout);
  }
  s = wait_status(options_.io_timeout);
  if (s.state != grbl::State::idle) {
    return {ErrorCode::controller_error,
            "GRBL is not idle after connecting (" + grbl::to_string(s.state) + ")"};
  }
  return Status::success();
}

Status GrblDriver::read_and_check_settings() {
  grbl::Settings settings;
  for (const std::string& line : command("$$", options_.io_timeout)) {
    const grbl::Message m = grbl::classify(line);
    if (m.kind == MessageKind::setting) {
      settings.values[m.code] = m.value;
    }
  }
  Capabilities caps = options_.capabilities;
  const std::string problem = detail::check_settings(settings, options_, caps);
  {
    std::lock_guard lock(state_mutex_);
    settings_ = settings;
    capabilities_ = caps;
  }
  if (!problem.empty()) {
    return {ErrorCode::controller_error, problem};
  }
  return Status::success();
}

void GrblDriver::disconnect() {
  if (executing_) {
    stop();
  }
  link_->close();
  connected_ = false;
  set_driver_state(DriverState::disconnected);
}

Status GrblDriver::refresh_state() {
  if (executing_) {
    return Status::success();  // the job keeps state() live
  }
  if (!connected_) {
    return {ErrorCode::not_connected, "refresh_state: connect() first"};
  }
  try {
    (void)wait_status(options_.io_timeout);
  } catch (const LinkError& e) {
    return {e.code(), e.what()};
  }
  return Status::success();
}

Status GrblDriver::pause() {
  const std::lock_guard lock(control_mutex_);
  if (!accepting_) {
    return {ErrorCode::invalid_goal, "pause: no job is running"};
  }
  pause_requested_ = true;
  try {
    write(std::string(1, grbl::kFeedHold));
  } catch (const LinkError& e) {
    return {e.code(), std::string("pause: ") + e.what()};
  }
  return Status::success();
}

Status GrblDriver::resume() {
  const std::lock_guard lock(control_mutex_);
  if (!accepting_) {
    return {ErrorCode::invalid_goal, "resume: no job is running"};
  }
  pause_requested_ = false;
  try {
    write(std::string(1, grbl::kCycleStart));
  } catch (const LinkError& e) {
    return {e.code(), std::string("resume: ") + e.what()};
  }
  return Status::success();
}

Status GrblDriver::stop() {
  const std::lock_guard lock(control_mutex_);
  stop_requested_ = true;
  // Not accepting: no job, or it is ending (its loop confirms the machine at rest itself).
  if (!accepting_) {
    return Status::success();
  }
  // The job loop confirms the stop and ends the job; the hold sent here makes it sooner.
  try {
    write(std::string(1, grbl::kFeedHold));
  } catch (const LinkError&) {
    // The loop finds the link down and says what it could and could not confirm.
  }
  return Status::success();
}

void GrblDriver::accept_requests(bool on) {
  const std::lock_guard lock(control_mutex_);
  accepting_ = on;
}

}  // namespace easel::robot
