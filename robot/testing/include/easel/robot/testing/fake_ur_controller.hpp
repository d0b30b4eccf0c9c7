#pragma once
// A fake Universal Robots controller for tests: Dashboard server, secondary interface (URScript in)
// and RTDE (protocol v2) on 127.0.0.1 with ephemeral ports. It runs the URScript programs it is
// sent with a small interpreter, in simulated time: moves are flown as straight lines at the
// commanded speed (pause decelerates in place), the executed tool path is recorded, RTDE streams
// the state, dashboard commands are honoured and faults injected on request. Like a real
// controller it keeps running its program when the PC's links drop, compiles long programs before
// running them (compile_ms_per_kb) and refuses commands in local control.
//
// The interpreter (robot/testing/src/urscript_*.cpp) is strict: it compiles a program to a flat op
// list before running it, and rejects at compile time anything outside the subset (the error names
// the line: "URScript line N '…': why"):
//   - one `def name():` … `end` per program; one statement per line; `#` comments, also after code;
//   - statements: `[local|global] name = expr`, calls, `if`/`elif`/`else`/`end`, `while`/`end`,
//     `break`, `halt`;
//   - expressions: numbers, "strings" (no escapes), True/False, variables, p[6 numbers], [lists of
//     numbers], x[i] (0-based), calls with positional and keyword arguments, and, loosest first,
//     or, and, not, == !=, < > <= >=, + -, * /, unary - (`and`/`or` evaluate both sides);
//   - built-ins (the manual's parameters and defaults): set_tcp, rtde_set_watchdog,
//     write_output_integer_register, textmsg, sleep, sync, stopj, stopl, get_actual_tcp_pose,
//     pose_trans, movel, movej (a pose target), socket_open, socket_read_binary_integer,
//     socket_close.
// Values are numbers (doubles: ints and floats are not told apart), booleans, strings, lists of
// numbers and poses. A type error at run time (indexing a number, an index out of range, a
// condition that is not a boolean, …) stops the program with last_script_error set, as does a loop
// that runs more than 100000 statements in one 2 ms step without blocking ("runtime too much
// behind"). Moves, sleep, sync and socket_open block the program until they complete, at a later
// 2 ms step; so does a socket read until its data is there (it returns the manual's [0, -1, …]
// on a timeout or a closed socket). Socket reads wait in real time (the PC sends in real time):
// their timeouts are real seconds (standing still while the program is paused: an assumption),
// all else is simulated time. The secondary interface takes a program to end at its first
// unindented `end` line.
//
// Simplifications, so tests read correctly: moves start at full speed (no acceleration ramps),
// blend radii are recorded but not flown (the recorded path goes through every waypoint), movej is
// flown as a straight line at `joint_move_mm_per_rad` × its joint speed (a move's t > 0 sets the
// speed to length / t), stopj/stopl stop at once (a move blocks the program, so nothing of it is
// moving then), set_tcp is checked but not applied (the pose is the TCP's), actual_q is a
// placeholder (no kinematics), socket_open connects only to IP literals and "localhost", and a
// program's sockets close when it ends, is stopped or replaced, and when the links drop (a
// socket_open during a drop_links outage fails).

#include <Eigen/Core>
#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "easel/robot/ur_driver.hpp"

namespace easel::robot::testing {

struct FakeUrOptions {
  double time_scale = 20.0;  ///< simulated seconds per real second
  double pause_deceleration_mm_s2 = 2000.0;
  double joint_move_mm_per_rad = 300.0;
  Eigen::Vector3d home_mm{300.0, 0.0, 300.0};
  /// 0: an ephemeral port. Fixed ports let a restarted fake (a rebooted controller) be found at
  /// the address the driver knows.
  UrPorts ports{0, 0, 0};
  /// >0: a program compiles this long per KiB (real time) before it runs.
  double compile_ms_per_kb = 0.0;
  /// A firewall between the arm and the PC: a program's socket_open fails.
  bool block_outgoing = false;
};

enum class FaultKind { none, drop_links, protective_stop, emergency_stop };

/// Fires while move number `move_index` (counted over all programs, from 0) is `fraction` done.
struct FaultTrigger {
  FaultKind kind = FaultKind::none;
  int move_index = 0;
  double fraction = 0.5;
  int outage_ms =
      0;  ///< drop_links: connections are refused (closed on accept) this long afterwards
  /// protective / emergency stop: the safety mode and the program's end reach RTDE this far apart
  /// (real ms), in either order; 0: in the same sample.
  int field_lag_ms = 0;
  bool runtime_first = false;  ///< the program reads stopped before the safety mode changes
};

struct RtdeBehaviour {
  bool refuse_protocol_version = false;  ///< answer 'V' with "not accepted"
  bool garble_handshake = false;         ///< answer 'V' with bytes that are not RTDE
  bool garble_stream = false;            ///< after 'S', send garbage instead of data packages
  int frame_period_ms = 0;  ///< >0: send data packages this far apart (real time): slow frames
};

struct PathSample {
  double time_s = 0.0;  ///< simulated
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();
  int program = 0;
  int move = -1;  ///< global move index being flown
};

struct ExecutedMove {
  int program = 0;
  int index = 0;  ///< global move index
  bool linear = true;
  Eigen::Vector3d start_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_mm = Eigen::Vector3d::Zero();
  double speed_mm_s = 0.0;
  double blend_mm = 0.0;
  bool completed = false;
};

struct RegisterWrite {
  int program = 0;
  double time_s = 0.0;
  std::int32_t value = 0;
  int address = 0;  ///< the output integer register written
};

struct PauseEvent {
  double requested_s = 0.0;  ///< simulated time the dashboard 'pause' arrived
  double halted_s = -1.0;    ///< simulated time the tool stood still (−1 while decelerating)
  Eigen::Vector3d halted_at_mm = Eigen::Vector3d::Zero();
  int move = -1;
};

class FakeUrController {
 public:
  explicit FakeUrController(FakeUrOptions options = {});
  ~FakeUrController();
  FakeUrController(const FakeUrController&) = delete;
  FakeUrController& operator=(const FakeUrController&) = delete;

  [[nodiscard]] UrPorts ports() const;

  void set_fault(const FaultTrigger& fault);
  /// Now, not at a move: aborts the program, closes every connection and refuses new ones for
  /// `outage` (what a drop_links fault does when it fires).
  void drop_links(std::chrono::milliseconds outage);
  void set_rtde_behaviour(const RtdeBehaviour& behaviour);
  /// Local or remote control (e-Series). In local control the secondary interface refuses
  /// programs, and the Dashboard refuses play/pause/stop; a Dashboard session opened in local
  /// control keeps refusing after the switch to remote (a new session is needed).
  void set_remote_control(bool remote);
  /// A program is loaded (playing, paused) or compiling.
  [[nodiscard]] bool program_running() const;
  /// Accept connections on every port but never write a byte.
  void set_silent(bool silent);
  /// Puts the tool somewhere, as jogging or freedrive on the pendant would (no program runs).
  void set_tool_pose(const Eigen::Vector3d& position_mm, const Eigen::Vector3d& rotation_vector);

  [[nodiscard]] double sim_time() const;
  [[nodiscard]] std::vector<PathSample> path() const;
  [[nodiscard]] std::vector<ExecutedMove> moves() const;
  [[nodiscard]] std::vector<RegisterWrite> register_writes() const;
  [[nodiscard]] std::vector<PauseEvent> pauses() const;
  [[nodiscard]] std::vector<std::string> dashboard_commands() const;
  [[nodiscard]] std::vector<std::string> programs() const;
  [[nodiscard]] int fault_count() const;  ///< faults fired so far
  /// RTDE clients dropped because they stopped reading (their data backed up), as a controller
  /// does after ~10 s.
  [[nodiscard]] int rtde_clients_dropped() const;
  /// RTDE connections accepted so far (every subscription is one).
  [[nodiscard]] int rtde_connections() const;
  /// The most bytes a program's socket held received but not yet read by the program: what the
  /// controller had to hold of the PC's stream.
  [[nodiscard]] std::size_t max_unread_motion_bytes() const;
  /// Times (simulated) a program's rtde_set_watchdog stopped or paused it.
  [[nodiscard]] std::vector<double> watchdog_trips() const;
  /// The last value an RTDE client wrote to input_int_register_<n>.
  [[nodiscard]] std::int32_t input_register(int n) const;
  [[nodiscard]] std::string last_script_error() const;
  /// What the programs' textmsg calls logged (s1 and s2 concatenated), oldest first.
  [[nodiscard]] std::vector<std::string> messages() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct CompiledProgram;  ///< the interpreter's op list (opaque)

/// A URScript program compiled by the fake's interpreter.
struct CompiledScript {
  int line_count = 0;  ///< lines of source text
  std::string name;    ///< the def's
  /// Every function call, one per call site in source order (an outer call before the calls in
  /// its arguments), e.g. "set_tcp", "rtde_set_watchdog", …
  std::vector<std::string> calls;
  std::shared_ptr<const CompiledProgram> program;
};

/// Compiles a `def name(): … end` program of the subset described above. Throws
/// std::invalid_argument naming the offending line ("URScript line N '…': why").
[[nodiscard]] CompiledScript compile_urscript(const std::string& script);

}  // namespace easel::robot::testing
