#pragma once
// The fake GRBL's machine: serial RX buffer, line parser, planner, motion, feed hold, reset,
// alarms and status reports, without any socket (fake_grbl.cpp feeds it bytes and ticks).

#include <chrono>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "easel/robot/testing/fake_grbl.hpp"

namespace easel::robot::testing::detail {

using Clock = std::chrono::steady_clock;

class GrblMachine {
 public:
  explicit GrblMachine(const FakeGrblOptions& options);

  /// One byte from the host: a real-time command acts at once, anything else enters the RX
  /// buffer (or is dropped, and recorded, when the buffer is full).
  void receive(char c, Clock::time_point now);
  /// Advances `dt_s` simulated seconds: motion, hold, dwell, homing, then the lines that can
  /// run, then a status report if one was asked for.
  void step(double dt_s, Clock::time_point now);
  /// What the machine has written since the last call.
  std::string take_output();
  void raise_alarm(int code, Clock::time_point now);
  void set_pins(std::string pins) { pins_ = std::move(pins); }
  void refuse(std::string text, int code) {
    refused_text_ = std::move(text);
    refused_code_ = code;
  }
  /// The machine's buttons act as the real-time commands do.
  void hold_button(bool pressed, Clock::time_point now);
  void start_button(Clock::time_point now) { cycle_start(now); }
  /// A new host connected: the first report carries WCO again.
  void connected() { reports_ = 0; }

  [[nodiscard]] std::string state_text() const;
  [[nodiscard]] const Eigen::Vector3d& position() const { return position_; }
  [[nodiscard]] double sim_time() const { return sim_time_; }
  [[nodiscard]] long lines_received() const { return lines_received_; }

  std::vector<std::string> violations;
  std::vector<std::string> lines;
  std::size_t max_rx = 0;
  std::vector<FakeGrblMove> moves;
  std::vector<FakeGrblEvent> events;

 private:
  enum class State { idle, run, hold, alarm, home };
  struct Block {
    Eigen::Vector3d from;
    Eigen::Vector3d to;
    double speed_mm_s;
    std::size_t move;  ///< index into moves
    double done_mm = 0.0;
  };
  enum class Outcome { answered, wait };

  void feed_hold(Clock::time_point now);
  void cycle_start(Clock::time_point now);
  void soft_reset(Clock::time_point now);
  void advance(double distance_budget_s, double speed_override, bool use_override);
  void step_motion(double dt_s, Clock::time_point now);
  void step_pending(double dt_s);
  void run_lines(Clock::time_point now);
  Outcome execute(const std::string& line, Clock::time_point now);
  Outcome execute_system(const std::string& line);
  Outcome execute_gcode(const std::string& line, Clock::time_point now);
  void report();
  void alarm(int code, Clock::time_point now);
  void flush();
  [[nodiscard]] double setting(int n) const;
  [[nodiscard]] double slowest(int first) const;
  [[nodiscard]] bool moving() const;
  void write_line(const std::string& text) { output_ += text + "\r\n"; }

  FakeGrblOptions options_;
  std::map<int, double> settings_;
  State state_ = State::idle;
  bool hold_complete_ = false;
  bool resume_after_hold_ = false;
  double hold_speed_ = 0.0;
  std::deque<char> rx_;
  std::deque<Block> planner_;
  /// A line being answered later: G4 (waits for the planner to empty, then dwells) or $H.
  enum class Pending { none, dwell, homing };
  Pending pending_ = Pending::none;
  double pending_left_s_ = 0.0;
  std::optional<double> feed_mm_min_;
  bool rapid_mode_ = true;
  Eigen::Vector3d position_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d planned_end_ = Eigen::Vector3d::Zero();
  double sim_time_ = 0.0;
  bool report_pending_ = false;
  int reports_ = 0;
  long lines_received_ = 0;
  std::string pins_;
  std::string refused_text_;
  int refused_code_ = 0;
  std::string output_;
};

}  // namespace easel::robot::testing::detail
