#include "easel/robot/urscript.hpp"

#include <Eigen/Geometry>
#include <cstdio>
#include <stdexcept>

namespace easel::robot {
namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6f", v);
  return buf;
}

std::string pose_literal(const std::array<double, 6>& p) {
  std::string s = "p[";
  for (std::size_t i = 0; i < 6; ++i) {
    if (i > 0) s.push_back(',');
    s.append(number(p[i]));
  }
  s.push_back(']');
  return s;
}

}  // namespace

std::int32_t encode_progress(int tag, int segments_done) {
  if (tag < 1 || tag > kMaxProgramTag) throw std::invalid_argument("progress tag out of range");
  if (segments_done < 0 || segments_done > 65535) {
    throw std::invalid_argument("progress segments_done out of range");
  }
  return static_cast<std::int32_t>(tag) * 65536 + segments_done;
}

Progress decode_progress(std::int32_t value) {
  if (value < 0) return {};
  return {static_cast<int>(value / 65536), static_cast<int>(value % 65536)};
}

std::array<double, 6> to_ur_pose(const Eigen::Vector3d& position_mm, const Eigen::Matrix3d& axes) {
  const Eigen::AngleAxisd aa(axes);
  const Eigen::Vector3d rv = aa.axis() * aa.angle();
  const Eigen::Vector3d m = position_mm / 1000.0;
  return {m.x(), m.y(), m.z(), rv.x(), rv.y(), rv.z()};
}

std::string generate_urscript(const ExecutionPlan& plan, const UrProgram& program,
                              const UrScriptOptions& options) {
  const int n = static_cast<int>(plan.segments.size());
  if (program.first_segment < 0 || program.first_segment > n) {
    throw std::invalid_argument("generate_urscript: first_segment " +
                                std::to_string(program.first_segment) + " outside [0, " +
                                std::to_string(n) + "]");
  }
  const std::string reg = std::to_string(options.progress_register);
  std::string s;
  s += "def " + options.program_name + "():\n";
  const Eigen::Vector3d& t = program.tip.offset_mm;
  s += "  set_tcp(" + pose_literal({t.x() / 1000.0, t.y() / 1000.0, t.z() / 1000.0, 0, 0, 0}) +
       ")\n";
  if (options.watchdog_hz > 0.0) {
    s += "  rtde_set_watchdog(\"input_int_register_" + std::to_string(options.keepalive_register) +
         "\", " + number(options.watchdog_hz) + ", \"stop\")\n";
  }
  s += "  write_output_integer_register(" + reg + ", " +
       std::to_string(encode_progress(program.tag, program.first_segment)) + ")\n";
  if (program.resume && program.first_segment < n) {
    s += "  movel(pose_trans(get_actual_tcp_pose(), p[0,0," +
         number(-options.resume_lift_mm / 1000.0) + ",0,0,0]), a=" +
         number(plan.segments[static_cast<std::size_t>(program.first_segment)]
                    .waypoints.front()
                    .acceleration_mm_s2 /
                1000.0) +
         ", v=" + number(0.05) + ")\n";
  }
  for (int k = program.first_segment; k < n; ++k) {
    const Segment& seg = plan.segments[static_cast<std::size_t>(k)];
    s += "  # segment " + std::to_string(k) + " " + planning::to_string(seg.kind) +
         (seg.stroke >= 0 ? " stroke " + std::to_string(seg.stroke) : std::string()) + "\n";
    for (std::size_t i = 0; i < seg.waypoints.size(); ++i) {
      const Waypoint& w = seg.waypoints[i];
      // The arm may start anywhere (first program, or after a link loss): reach the first point in
      // free space rather than along a straight line of unknown length.
      const bool first_move = k == program.first_segment && i == 0;
      if (w.joint_move || first_move) {
        s += "  movej(" + pose_literal(to_ur_pose(w.position_mm, w.axes)) +
             ", a=" + number(plan.joint_acceleration_rad_s2) +
             ", v=" + number(plan.joint_speed_rad_s) + ", r=0.000000)\n";
      } else {
        s += "  movel(" + pose_literal(to_ur_pose(w.position_mm, w.axes)) +
             ", a=" + number(w.acceleration_mm_s2 / 1000.0) +
             ", v=" + number(w.speed_mm_s / 1000.0) + ", r=" + number(w.blend_mm / 1000.0) + ")\n";
      }
      if (w.dwell_s > 0.0) s += "  sleep(" + number(w.dwell_s) + ")\n";
    }
    s += "  write_output_integer_register(" + reg + ", " +
         std::to_string(encode_progress(program.tag, k + 1)) + ")\n";
  }
  s += "end\n";
  return s;
}

}  // namespace easel::robot
