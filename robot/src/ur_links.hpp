#pragma once
// The UR driver's three links: Dashboard server (text), RTDE (binary state stream), secondary
// interface (URScript in). Each method either succeeds or throws LinkError; every read and write
// has a deadline.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "easel/robot/rtde.hpp"
#include "timed_socket.hpp"

namespace easel::robot::detail {

class DashboardLink {
 public:
  DashboardLink() : socket_("dashboard server") {}
  /// Connects and reads the server's greeting line.
  void connect(const std::string& host, std::uint16_t port, Millis timeout);
  /// Sends one command line and returns the reply line.
  std::string command(const std::string& line, Millis timeout);
  /// Sends a command and requires the reply to start with `expected`; otherwise controller_error
  /// naming the command and the reply.
  std::string command_expect(const std::string& line, const std::string& expected, Millis timeout);
  void close() { socket_.close(); }
  [[nodiscard]] bool is_open() const { return socket_.is_open(); }
  /// The driver's address on the controller's network, and the controller's.
  [[nodiscard]] std::string local_address() const { return socket_.local_address(); }
  [[nodiscard]] std::string remote_address() const { return socket_.remote_address(); }

 private:
  TimedSocket socket_;
};

/// One decoded RTDE sample of the driver's output recipe.
struct RtdeSample {
  double timestamp_s = 0.0;
  std::array<double, 6> tcp_pose{};  ///< m, axis·angle
  std::array<double, 6> q{};
  std::array<double, 6> tcp_force{};
  int runtime_state = 0;
  int robot_mode = 0;
  int safety_mode = 0;
  std::int32_t progress_register = 0;
  std::int32_t consumed_register = 0;  ///< motion messages the control program has read
};

/// RTDE runtime_state values (UR RTDE guide).
enum RuntimeState {
  kStopping = 0,
  kStopped = 1,
  kPlaying = 2,
  kPausing = 3,
  kPaused = 4,
  kResuming = 5
};
/// RTDE robot_mode: RUNNING (powered, brakes released).
inline constexpr int kRobotModeRunning = 7;
/// RTDE safety_mode values (the rest: ur_safety.hpp).
enum SafetyMode {
  kSafetyNormal = 1,
  kSafetyReduced = 2,
  kProtectiveStop = 3,
  kRecovery = 4,
  kSafeguardStop = 5,
  kSystemEmergencyStop = 6,
  kRobotEmergencyStop = 7,
  kViolation = 8,
  kFault = 9,
};

/// The registers the control program and the driver share (UrScriptOptions).
struct RtdeRegisters {
  int progress = 24;
  int consumed = 25;
  int keepalive = 24;
};

/// The output recipe the driver subscribes to (names as in the UR RTDE guide).
[[nodiscard]] std::vector<std::string> driver_output_recipe(const RtdeRegisters& registers);

class RtdeLink {
 public:
  RtdeLink() : socket_("RTDE") {}
  /// Connects, negotiates protocol version 2, reads the controller version, sets up the output
  /// recipe and the keep-alive input (input_int_register_<registers.keepalive>), starts the stream.
  void connect(const std::string& host, std::uint16_t port, Millis timeout, double frequency_hz,
               const RtdeRegisters& registers);
  /// Writes the keep-alive input: the job program stops the arm when it stops changing
  /// (rtde_set_watchdog in urscript.cpp).
  void write_keepalive(std::int32_t counter, Millis timeout);
  /// The next data package (text messages in between are kept in last_message()).
  RtdeSample read_sample(Millis timeout);
  /// Drops every complete package already received (a partial one is kept), so the next
  /// read_sample is of the controller as it is now, not as it was when a reader fell behind.
  void discard_received(Millis timeout);
  void close();
  [[nodiscard]] const rtde::ControllerVersion& controller_version() const { return version_; }
  [[nodiscard]] const std::string& last_message() const { return last_message_; }

 private:
  rtde::Frame read_frame(Millis timeout);
  rtde::Frame await_reply(rtde::PackageType type, Millis timeout);

  TimedSocket socket_;
  std::vector<std::uint8_t> buffer_;
  rtde::OutputRecipe recipe_;
  rtde::OutputRecipe input_recipe_;
  rtde::ControllerVersion version_;
  std::string last_message_;
};

/// Sends one URScript program to the secondary interface (connect, write, close).
void send_program(const std::string& host, std::uint16_t port, const std::string& script,
                  Millis timeout);

}  // namespace easel::robot::detail
