#pragma once
// GRBL 1.1's serial protocol, pure and bounded (no I/O): what the controller's lines mean, its
// documented error and alarm codes by name, `?` status reports, `$$` settings, and the
// character-counting flow control that keeps the controller's serial RX buffer from overflowing.
// Sources: gnea/grbl doc/markdown/interface.md, doc/markdown/commands.md, doc/csv/*.csv,
// grbl/serial.h (RX_BUFFER_SIZE 128), grbl/protocol.h (LINE_BUFFER_SIZE 80).

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace easel::robot::grbl {

/// Real-time commands: picked off the serial stream as they arrive, never enter the RX buffer and
/// are never answered with `ok`.
inline constexpr char kStatusQuery = '?';
inline constexpr char kFeedHold = '!';
inline constexpr char kCycleStart = '~';
inline constexpr char kSoftReset = 0x18;

/// GRBL 1.1's serial RX buffer (bytes a host may have sent and not yet seen answered).
inline constexpr std::size_t kRxBufferBytes = 128;
/// The longest line GRBL takes, without its terminator (LINE_BUFFER_SIZE 80, one byte kept for the
/// terminating zero); longer lines are refused with error:11.
inline constexpr std::size_t kMaxLineChars = 79;

/// A documented code: `name` is the short form (GRBL 1.0's message), `meaning` the description.
struct Code {
  int code = 0;
  std::string_view name;
  std::string_view meaning;
};

/// error:N (1–38) and ALARM:N (1–10) as GRBL documents them; nullopt for a code not documented.
[[nodiscard]] std::optional<Code> error_code(int code);
[[nodiscard]] std::optional<Code> alarm_code(int code);
/// "error:22 (Undefined feed rate: Feed rate has not yet been set or is undefined.)", or
/// "error:99 (undocumented)".
[[nodiscard]] std::string describe_error(int code);
[[nodiscard]] std::string describe_alarm(int code);

enum class State { idle, run, hold, jog, alarm, door, check, home, sleep };
[[nodiscard]] std::string to_string(State state);

/// A `<…>` real-time status report. Position fields come as GRBL sends them: MPos or WPos
/// (one of the two, set by $10), WCO only every 10–30 reports.
struct Status {
  State state = State::idle;
  int substate = -1;  ///< Hold:0 complete / Hold:1 decelerating; Door:0…3; −1 when absent
  std::optional<Eigen::Vector3d> machine_mm;      ///< MPos
  std::optional<Eigen::Vector3d> work_mm;         ///< WPos
  std::optional<Eigen::Vector3d> work_offset_mm;  ///< WCO (WPos = MPos − WCO)
  std::optional<double> feed_mm_min;              ///< FS (or F without a variable spindle)
  std::optional<double> spindle_rpm;
  std::optional<int> planner_blocks_free;  ///< Bf
  std::optional<int> rx_bytes_free;        ///< Bf
  std::optional<long> line_number;         ///< Ln
  std::string pins;                        ///< Pn: triggered inputs, e.g. "XP"; empty when none

  /// Not moving: Idle, a finished feed hold (Hold:0), or stopped for the safety door (Door:0
  /// closed and ready to resume, Door:1 still ajar).
  [[nodiscard]] bool at_rest() const;
};

struct StatusParse {
  std::optional<Status> status;
  std::string error;  ///< why the line is not a status report (when status is empty)
};

/// Parses one status report line ("<Idle|MPos:0.000,0.000,0.000|FS:0,0>"). Unknown fields are
/// skipped (GRBL may add fields); a malformed known field, an unknown state or a report without a
/// position is an error.
[[nodiscard]] StatusParse parse_status(std::string_view line);

/// Tracks WCO across reports and gives the machine position whichever of MPos/WPos was sent.
class PositionTracker {
 public:
  /// The machine position of `report` (MPos, or WPos + the last WCO seen; nullopt for WPos before
  /// any WCO).
  std::optional<Eigen::Vector3d> machine_position(const Status& report);

 private:
  std::optional<Eigen::Vector3d> offset_;
};

enum class MessageKind {
  ok,        ///< a line was taken (counts for the stream)
  error,     ///< error:N, a line was refused (counts for the stream)
  alarm,     ///< ALARM:N (push)
  status,    ///< <…> (push)
  welcome,   ///< "Grbl 1.1h ['$' for help]" after power-up or a reset (push)
  setting,   ///< $N=value (push, answers $$)
  feedback,  ///< [MSG:…], [GC:…], [VER:…], … (push)
  startup,   ///< >line:ok (push: a startup line ran; its ok is not the stream's)
  empty,
  other,
};

struct Message {
  MessageKind kind = MessageKind::other;
  int code = 0;      ///< error:N / ALARM:N; the setting's number for $N=value
  double value = 0;  ///< the setting's value
  std::string text;  ///< the whole line
};

/// Classifies one line from the controller (without its line terminator).
[[nodiscard]] Message classify(std::string_view line);

/// The `$$` settings, by number.
struct Settings {
  std::map<int, double> values;
  [[nodiscard]] std::optional<double> get(int number) const;
};

/// Setting numbers the driver reads (doc/csv/setting_codes_en_US.csv).
namespace setting {
inline constexpr int status_report_mask = 10;
inline constexpr int report_inches = 13;
inline constexpr int soft_limits = 20;
inline constexpr int hard_limits = 21;
inline constexpr int homing = 22;
inline constexpr int steps_per_mm_x = 100;  ///< +1 Y, +2 Z
inline constexpr int max_rate_x = 110;      ///< mm/min; +1 Y, +2 Z
inline constexpr int acceleration_x = 120;  ///< mm/s²; +1 Y, +2 Z
inline constexpr int max_travel_x = 130;    ///< mm; +1 Y, +2 Z
}  // namespace setting

/// Splits the byte stream from the controller into lines ("\r\n" or "\n"). A line longer than
/// `max_line` bytes is a protocol error (GRBL's longest, a status report, is under 120).
class LineReader {
 public:
  explicit LineReader(std::size_t max_line = 512) : max_line_(max_line) {}
  /// Appends bytes; returns the complete lines. Sets `overlong` and drops the partial line when a
  /// line grows past the bound.
  std::vector<std::string> feed(std::string_view bytes);
  [[nodiscard]] bool overlong() const { return overlong_; }
  void clear() {
    partial_.clear();
    overlong_ = false;
  }

 private:
  std::size_t max_line_;
  std::string partial_;
  bool overlong_ = false;
};

/// Character-counting flow control (interface.md, "Streaming Protocol: Character-Counting"): the
/// bytes of every line sent and not yet answered (`ok` or `error:N`) are in the controller's RX
/// buffer, so a line is sent only when it fits beside them. Each line carries a tag the caller
/// gets back when the line is answered.
class StreamWindow {
 public:
  explicit StreamWindow(std::size_t rx_buffer_bytes = kRxBufferBytes);

  /// Whether a line of `bytes` (terminator included) may be sent now.
  [[nodiscard]] bool fits(std::size_t bytes) const;
  /// Records a sent line. Throws std::logic_error when it does not fit.
  void sent(std::size_t bytes, int tag);
  /// The oldest unanswered line, answered now; nullopt when no line is waiting (an `ok` nobody
  /// asked for: the caller's protocol error).
  std::optional<int> answered();
  [[nodiscard]] std::size_t in_flight_bytes() const { return in_flight_; }
  [[nodiscard]] std::size_t lines_waiting() const { return lines_.size(); }
  [[nodiscard]] std::size_t capacity() const { return capacity_; }
  void clear();

 private:
  struct Line {
    std::size_t bytes;
    int tag;
  };
  std::size_t capacity_;
  std::size_t in_flight_ = 0;
  std::deque<Line> lines_;
};

}  // namespace easel::robot::grbl
