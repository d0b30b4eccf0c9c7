#pragma once
// A fake GRBL 1.1 controller for tests, on a TCP port of 127.0.0.1 (as behind a serial-to-network
// bridge), modelled on GRBL's documented behaviour (gnea/grbl doc/markdown/interface.md,
// commands.md):
//   - a 128-byte serial RX buffer: the bytes of a line stay in it until the line is answered
//     (`ok`/`error:N`), as character counting assumes; a byte that arrives when it is full is
//     dropped and recorded as a violation (a test asserts there are none);
//   - real-time commands picked off the stream: `?` (one report per burst of queries, at the next
//     tick), `!` feed hold (Hold:1 while decelerating, Hold:0 when stopped; Idle → Hold:0),
//     `~` cycle start, 0x18 soft reset (flushes everything; in motion it raises ALARM:3, at rest
//     the position is kept), then the welcome line;
//   - a planner of 16 blocks: a motion line is answered when it enters the planner and waits
//     (with every byte behind it in the RX buffer) while the planner is full; G4 waits until the
//     planner is empty and every motion has finished, dwells, and only then answers;
//   - the G-code the driver sends (G0, G1, G4 P, G21, G90, G94, G53, F, X, Y, Z) with GRBL's
//     errors for anything else (error:20, 22, 28, 9 in alarm, 11 for an overlong line); `$$`,
//     `$H` (error:5 without $22=1), `$X`;
//   - alarms on request (hard limit: halt, flush, ALARM:1), soft limits when $20=1 (ALARM:2), and
//     power-up in alarm (homing enabled, "[MSG:'$H'|'$X' to unlock]");
//   - faults: the link dropped after a given number of lines (the machine keeps running what it
//     has, as a controller behind a bridge does) and new connections refused for a while.
// Time is simulated at `time_scale` × real time in 1 ms ticks; moves run at their feed (rapids at
// the slowest $11x) with no acceleration ramps, except a feed hold, which decelerates at the
// slowest $12x. Real-time commands and their effects are recorded with real timestamps, so a test
// can measure how fast a hold took effect.

#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace easel::robot::testing {

struct FakeGrblOptions {
  double time_scale = 20.0;  ///< simulated seconds per real second
  std::size_t rx_buffer_bytes = 128;
  std::size_t planner_blocks = 16;
  /// Settings changed from the fake's defaults ($100–$102 80 steps/mm, $110–$112 6000 mm/min,
  /// $120–$122 2000 mm/s², $130 400, $131 300, $132 100 mm, $10=1 MPos, $22=0, $20=0).
  std::map<int, double> settings;
  /// Power up in alarm, as GRBL does with homing enabled.
  bool start_in_alarm = false;
  Eigen::Vector3d start_mm = Eigen::Vector3d::Zero();        ///< machine position at power-up
  Eigen::Vector3d work_offset_mm = Eigen::Vector3d::Zero();  ///< WCO (reported with $10=0)
  std::uint16_t port = 0;                                    ///< 0: an ephemeral port
  /// A pseudo-terminal instead of TCP: device() is the serial device to open (as a USB-serial
  /// adapter's /dev/ttyUSB0). The link cannot be dropped then.
  bool serial_pty = false;
};

struct FakeGrblMove {
  Eigen::Vector3d from_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d to_mm = Eigen::Vector3d::Zero();
  double feed_mm_min = 0.0;
  bool rapid = false;
  bool completed = false;
};

/// A real-time command or what it caused, with the real time it happened.
struct FakeGrblEvent {
  std::string
      what;  ///< "feed_hold", "hold_complete", "cycle_start", "running", "reset", "alarm:N", "drop"
  std::chrono::steady_clock::time_point at;
};

class FakeGrbl {
 public:
  explicit FakeGrbl(const FakeGrblOptions& options = {});
  ~FakeGrbl();
  FakeGrbl(const FakeGrbl&) = delete;
  FakeGrbl& operator=(const FakeGrbl&) = delete;

  [[nodiscard]] std::uint16_t port() const;
  /// The pseudo-terminal's device path with serial_pty; empty otherwise.
  [[nodiscard]] std::string device() const;

  /// Protocol violations by the host (RX overflow, ...). A test asserts this is empty.
  [[nodiscard]] std::vector<std::string> violations() const;
  /// The most bytes the RX buffer ever held.
  [[nodiscard]] std::size_t max_rx_fill() const;
  [[nodiscard]] std::vector<FakeGrblMove> moves() const;
  /// Every line received, in order (without terminator).
  [[nodiscard]] std::vector<std::string> lines() const;
  [[nodiscard]] std::vector<FakeGrblEvent> events() const;
  /// "Idle", "Run", "Hold:0", "Hold:1", "Alarm", "Home".
  [[nodiscard]] std::string state() const;
  [[nodiscard]] Eigen::Vector3d position_mm() const;
  [[nodiscard]] int connections() const;
  [[nodiscard]] double sim_time_s() const;

  /// Raises ALARM:code at the next tick: motion halts, planner and RX buffer are flushed.
  void raise_alarm(int code);
  /// Closes the connection when the n-th line (counted from now) has arrived, then refuses new
  /// connections for `refuse_for` (real time). The machine keeps running what it has.
  void drop_link_after_lines(int n, std::chrono::milliseconds refuse_for);
  /// Changes the simulated time's rate from now on (a test measures at 1× and then finishes fast).
  void set_time_scale(double time_scale);
  /// A controller that hangs: it keeps the connection but answers nothing (and stops moving).
  void set_silent(bool silent);
  /// Answers every line containing `text` with error:`code` instead of running it.
  void refuse_lines_containing(const std::string& text, int code);
  /// The machine's own feed-hold button (Pn:H while pressed) and cycle-start button.
  void press_feed_hold_button(bool pressed);
  void press_cycle_start_button();
  /// Input pins reported as triggered (Pn:), e.g. "H" for the feed-hold button.
  void set_pins(const std::string& pins);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace easel::robot::testing
