#include "easel/robot/urscript.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "control_program_text.hpp"

namespace easel::robot {
namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6f", v);
  return buf;
}

void replace_all(std::string& text, const std::string& key, const std::string& value) {
  const std::string token = "{{" + key + "}}";
  for (auto at = text.find(token); at != std::string::npos; at = text.find(token, at)) {
    text.replace(at, token.size(), value);
    at += value.size();
  }
}

// The host lands inside a URScript string literal: only what an address or a name can hold.
void check_host(const std::string& host) {
  if (host.empty() || host.size() > 253) {
    throw std::invalid_argument("control_program: the motion host must be 1–253 characters");
  }
  for (const char c : host) {
    const bool ok = (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                    c == '.' || c == '-' || c == ':';
    if (!ok) {
      throw std::invalid_argument("control_program: the motion host '" + host +
                                  "' is not an address");
    }
  }
}

void check_register(int index, const char* what) {
  if (index < 24 || index > 47) {
    throw std::invalid_argument(std::string("UrScriptOptions.") + what +
                                " must be an RTDE client register, 24..47");
  }
}

std::int32_t micro(double v, const char* what) {
  const double scaled = std::round(v * 1e6);
  if (!(std::abs(scaled) <= 2147483647.0)) {
    throw std::invalid_argument(std::string("motion_messages: ") + what + " " + number(v) +
                                " does not fit the wire (|value| × 1e6 ≤ 2^31)");
  }
  return static_cast<std::int32_t>(scaled);
}

MotionMessage move_message(MotionCommand kind, const std::array<double, 6>& pose, double speed,
                           double acceleration, double blend_m, double dwell_s,
                           std::int32_t progress) {
  MotionMessage m{};
  m[0] = static_cast<std::int32_t>(kind);
  for (std::size_t i = 0; i < 6; ++i) {
    m[1 + i] = micro(pose[i], "pose");
  }
  m[7] = micro(speed, "speed");
  m[8] = micro(acceleration, "acceleration");
  m[9] = micro(blend_m, "blend");
  m[10] = micro(dwell_s, "dwell");
  m[11] = progress;
  return m;
}

}  // namespace

std::int32_t encode_progress(int tag, int segments_done) {
  if (tag < 1 || tag > kMaxProgramTag) {
    throw std::invalid_argument("progress tag out of range");
  }
  if (segments_done < 0 || segments_done > 65535) {
    throw std::invalid_argument("progress segments_done out of range");
  }
  return static_cast<std::int32_t>(tag) * 65536 + segments_done;
}

Progress decode_progress(std::int32_t value) {
  if (value < 0) {
    return {};
  }
  return {static_cast<int>(value / 65536), static_cast<int>(value % 65536)};
}

std::array<double, 6> to_ur_pose(const Eigen::Vector3d& position_mm, const Eigen::Matrix3d& axes) {
  const Eigen::AngleAxisd aa(axes);
  const Eigen::Vector3d rv = aa.axis() * aa.angle();
  const Eigen::Vector3d m = position_mm / 1000.0;
  return {m.x(), m.y(), m.z(), rv.x(), rv.y(), rv.z()};
}

std::string control_program(const UrProgram& program, const UrScriptOptions& options) {
  check_host(program.host);
  check_register(options.progress_register, "progress_register");
  check_register(options.consumed_register, "consumed_register");
  check_register(options.keepalive_register, "keepalive_register");
  if (options.progress_register == options.consumed_register) {
    throw std::invalid_argument("UrScriptOptions: progress and consumed registers must differ");
  }
  if (!(options.watchdog_hz > 0.0 && options.watchdog_hz <= 500.0)) {
    throw std::invalid_argument("UrScriptOptions.watchdog_hz must be in (0, 500]");
  }
  if (!(options.motion_read_timeout_s > 0.0 && options.motion_read_timeout_s <= 60.0)) {
    throw std::invalid_argument("UrScriptOptions.motion_read_timeout_s must be in (0, 60]");
  }
  if (program.port == 0) {
    throw std::invalid_argument("control_program: the motion port is 0");
  }
  const Eigen::Vector3d t = program.tip.offset_mm / 1000.0;
  std::string s = detail::kControlProgramTemplate;
  replace_all(s, "TCP", number(t.x()) + "," + number(t.y()) + "," + number(t.z()) + ",0,0,0");
  replace_all(s, "KEEPALIVE_REGISTER", std::to_string(options.keepalive_register));
  replace_all(s, "WATCHDOG_HZ", number(options.watchdog_hz));
  replace_all(s, "CONSUMED_REGISTER", std::to_string(options.consumed_register));
  replace_all(s, "PROGRESS_REGISTER", std::to_string(options.progress_register));
  replace_all(s, "START_PROGRESS",
              std::to_string(encode_progress(program.tag, program.first_segment)));
  replace_all(s, "HOST", program.host);
  replace_all(s, "PORT", std::to_string(program.port));
  replace_all(s, "READ_TIMEOUT_S", number(options.motion_read_timeout_s));
  return s;
}

std::vector<MotionMessage> motion_messages(const ExecutionPlan& plan, const UrProgram& program,
                                           const UrScriptOptions& options) {
  const int n = static_cast<int>(plan.segments.size());
  if (program.first_segment < 0 || program.first_segment > n) {
    throw std::invalid_argument("motion_messages: first_segment " +
                                std::to_string(program.first_segment) + " outside [0, " +
                                std::to_string(n) + "]");
  }
  std::vector<MotionMessage> out;
  if (program.resume && program.first_segment < n) {
    const double a = plan.segments[static_cast<std::size_t>(program.first_segment)]
                         .waypoints.front()
                         .acceleration_mm_s2 /
                     1000.0;
    out.push_back(move_message(MotionCommand::tool_lift,
                               {0, 0, -options.resume_lift_mm / 1000.0, 0, 0, 0}, 0.05, a, 0, 0,
                               0));
  }
  for (int k = program.first_segment; k < n; ++k) {
    const Segment& seg = plan.segments[static_cast<std::size_t>(k)];
    for (std::size_t i = 0; i < seg.waypoints.size(); ++i) {
      const Waypoint& w = seg.waypoints[i];
      // The arm may start anywhere (first program, or after a link loss): reach the first point in
      // free space rather than along a straight line of unknown length.
      const bool joint = w.joint_move || (k == program.first_segment && i == 0);
      const std::int32_t progress =
          i + 1 == seg.waypoints.size() ? encode_progress(program.tag, k + 1) : 0;
      const auto pose = to_ur_pose(w.position_mm, w.axes);
      if (joint) {
        out.push_back(move_message(MotionCommand::joint, pose, plan.joint_speed_rad_s,
                                   plan.joint_acceleration_rad_s2, 0.0, w.dwell_s, progress));
      } else {
        out.push_back(move_message(MotionCommand::linear, pose, w.speed_mm_s / 1000.0,
                                   w.acceleration_mm_s2 / 1000.0, w.blend_mm / 1000.0, w.dwell_s,
                                   progress));
      }
    }
    if (seg.waypoints.empty()) {
      throw std::invalid_argument("motion_messages: segment " + std::to_string(k) +
                                  " has no waypoints");
    }
  }
  out.push_back(MotionMessage{});  // MotionCommand::end
  return out;
}

std::array<std::uint8_t, kMotionMessageBytes> to_wire(const MotionMessage& m) {
  std::array<std::uint8_t, kMotionMessageBytes> bytes{};
  for (std::size_t i = 0; i < m.size(); ++i) {
    const auto u = static_cast<std::uint32_t>(m[i]);
    bytes[4 * i] = static_cast<std::uint8_t>(u >> 24);
    bytes[4 * i + 1] = static_cast<std::uint8_t>(u >> 16);
    bytes[4 * i + 2] = static_cast<std::uint8_t>(u >> 8);
    bytes[4 * i + 3] = static_cast<std::uint8_t>(u);
  }
  return bytes;
}

}  // namespace easel::robot
