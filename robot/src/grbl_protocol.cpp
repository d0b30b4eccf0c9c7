#include "easel/robot/grbl_protocol.hpp"

#include <array>
#include <stdexcept>

#include "easel/core/query.hpp"

namespace easel::robot::grbl {
namespace {

// doc/csv/error_codes_en_US.csv and alarm_codes_en_US.csv (GRBL 1.1): the 1.0 message as the
// name, the description shortened.
constexpr std::array<Code, 36> kErrors{{
    {1, "Expected command letter", "a G-code word has no letter"},
    {2, "Bad number format", "a value is missing or not a valid number"},
    {3, "Invalid statement", "the '$' system command is not recognised"},
    {4, "Value < 0", "a negative value where a positive one is expected"},
    {5, "Setting disabled", "homing is not enabled in the settings ($22)"},
    {6, "Value < 3 usec", "the step pulse must be longer than 3 us"},
    {7, "EEPROM read fail. Using defaults", "EEPROM read failed; defaults restored"},
    {8, "Not idle", "a '$' command needs the machine IDLE"},
    {9, "G-code lock", "G-code is locked out in the alarm or jog state"},
    {10, "Homing not enabled", "soft limits need homing enabled"},
    {11, "Line overflow", "the line is longer than the controller's line buffer"},
    {12, "Step rate > 30kHz", "the setting would exceed the maximum step rate"},
    {13, "Check Door", "the safety door is open"},
    {14, "Line length exceeded", "build info or startup line too long for EEPROM"},
    {15, "Travel exceeded", "the jog target exceeds the machine's travel"},
    {16, "Invalid jog command", "jog command without '=' or with prohibited G-code"},
    {17, "Setting disabled", "laser mode needs PWM output"},
    {20, "Unsupported command", "unsupported or invalid G-code command in the block"},
    {21, "Modal group violation", "two G-code commands of one modal group in the block"},
    {22, "Undefined feed rate", "the feed rate has not been set"},
    {23, "Invalid gcode ID:23", "the command needs an integer value"},
    {24, "Invalid gcode ID:24", "two commands in the block both need the axis words"},
    {25, "Invalid gcode ID:25", "a word is repeated in the block"},
    {26, "Invalid gcode ID:26", "the command needs axis words and the block has none"},
    {27, "Invalid gcode ID:27", "the line number is outside 1..9999999"},
    {28, "Invalid gcode ID:28", "the command is missing a required P or L word"},
    {29, "Invalid gcode ID:29", "G59.x work coordinate systems are not supported"},
    {30, "Invalid gcode ID:30", "G53 is allowed only with G0 and G1"},
    {31, "Invalid gcode ID:31", "axis words but no command or modal state uses them"},
    {32, "Invalid gcode ID:32", "an arc without an axis word in its plane"},
    {33, "Invalid gcode ID:33", "the motion command's target is invalid"},
    {34, "Invalid gcode ID:34", "the arc radius is invalid"},
    {35, "Invalid gcode ID:35", "an arc without an offset word in its plane"},
    {36, "Invalid gcode ID:36", "unused words left in the block"},
    {37, "Invalid gcode ID:37", "tool length offset on an axis other than the configured one"},
    {38, "Invalid gcode ID:38", "tool number above the supported maximum"},
}};

constexpr std::array<Code, 10> kAlarms{{
    {1, "Hard limit", "a hard limit switch triggered; position likely lost, re-home"},
    {2, "Soft limit", "a motion target exceeds the machine's travel; position retained"},
    {3, "Abort during cycle", "reset while in motion; position likely lost, re-home"},
    {4, "Probe fail", "the probe was not in its expected initial state"},
    {5, "Probe fail", "the probe did not make contact within the programmed travel"},
    {6, "Homing fail", "the homing cycle was reset"},
    {7, "Homing fail", "the safety door opened during homing"},
    {8, "Homing fail", "pull-off did not clear the limit switch"},
    {9, "Homing fail", "no limit switch found within the search distance"},
    {10, "Homing fail", "the second switch of a dual axis did not trigger"},
}};

template <std::size_t N>
std::optional<Code> find(const std::array<Code, N>& table, int code) {
  for (const Code& c : table) {
    if (c.code == code) {
      return c;
    }
  }
  return std::nullopt;
}

std::string describe(const char* prefix, const std::optional<Code>& c, int code) {
  std::string out = prefix + std::to_string(code);
  if (!c) {
    return out + " (undocumented)";
  }
  return out + " (" + std::string(c->name) + ": " + std::string(c->meaning) + ")";
}

bool parse_double(std::string_view text, double& out) {
  const auto value = core::parse_number<double>(text);
  out = value.value_or(out);
  return value.has_value();
}

template <typename T>
bool parse_int(std::string_view text, T& out) {
  const auto value = core::parse_number<T>(text);
  out = value.value_or(out);
  return value.has_value();
}

std::vector<std::string_view> split(std::string_view text, char sep) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t at = text.find(sep, start);
    out.push_back(
        text.substr(start, at == std::string_view::npos ? text.size() - start : at - start));
    if (at == std::string_view::npos) {
      return out;
    }
    start = at + 1;
  }
}

/// Three (or four: a later A axis, ignored) comma-separated numbers.
bool parse_vector(std::string_view text, Eigen::Vector3d& out) {
  const auto parts = split(text, ',');
  if (parts.size() < 3 || parts.size() > 4) {
    return false;
  }
  for (int i = 0; i < 3; ++i) {
    if (!parse_double(parts[static_cast<std::size_t>(i)], out[i])) {
      return false;
    }
  }
  return true;
}

std::optional<State> parse_state(std::string_view name) {
  static constexpr std::array<std::pair<std::string_view, State>, 9> kStates{{
      {"Idle", State::idle},
      {"Run", State::run},
      {"Hold", State::hold},
      {"Jog", State::jog},
      {"Alarm", State::alarm},
      {"Door", State::door},
      {"Check", State::check},
      {"Home", State::home},
      {"Sleep", State::sleep},
  }};
  for (const auto& [text, state] : kStates) {
    if (text == name) {
      return state;
    }
  }
  return std::nullopt;
}

/// One `type:values` field after the state; returns an error text or empty.
std::string parse_field(std::string_view field, Status& s) {
  const std::size_t colon = field.find(':');
  if (colon == std::string_view::npos) {
    return {};  // unknown shape: a later GRBL's field
  }
  const std::string_view type = field.substr(0, colon);
  const std::string_view value = field.substr(colon + 1);
  std::string bad = "malformed " + std::string(type) + " field '" + std::string(field) + "'";
  Eigen::Vector3d v;
  if (type == "MPos" || type == "WPos" || type == "WCO") {
    if (!parse_vector(value, v)) {
      return bad;
    }
    (type == "MPos" ? s.machine_mm : type == "WPos" ? s.work_mm : s.work_offset_mm) = v;
  } else if (type == "FS" || type == "F") {
    const auto parts = split(value, ',');
    double feed = 0.0;
    double rpm = 0.0;
    if (parts.size() != (type == "FS" ? 2u : 1u) || !parse_double(parts[0], feed)) {
      return bad;
    }
    if (type == "FS" && !parse_double(parts[1], rpm)) {
      return bad;
    }
    s.feed_mm_min = feed;
    if (type == "FS") {
      s.spindle_rpm = rpm;
    }
  } else if (type == "Bf") {
    const auto parts = split(value, ',');
    int blocks = 0;
    int bytes = 0;
    if (parts.size() != 2 || !parse_int(parts[0], blocks) || !parse_int(parts[1], bytes)) {
      return bad;
    }
    s.planner_blocks_free = blocks;
    s.rx_bytes_free = bytes;
  } else if (type == "Ln") {
    long line = 0;
    if (!parse_int(value, line)) {
      return bad;
    }
    s.line_number = line;
  } else if (type == "Pn") {
    if (value.empty() || value.find_first_not_of("XYZAPDHRS") != std::string_view::npos) {
      return bad;
    }
    s.pins = std::string(value);
  }
  return {};  // Ov, A and any field a later version adds
}

}  // namespace

std::optional<Code> error_code(int code) {
  return find(kErrors, code);
}

std::optional<Code> alarm_code(int code) {
  return find(kAlarms, code);
}

std::string describe_error(int code) {
  return describe("error:", error_code(code), code);
}

std::string describe_alarm(int code) {
  return describe("ALARM:", alarm_code(code), code);
}

std::string to_string(State state) {
  switch (state) {
    case State::idle:
      return "Idle";
    case State::run:
      return "Run";
    case State::hold:
      return "Hold";
    case State::jog:
      return "Jog";
    case State::alarm:
      return "Alarm";
    case State::door:
      return "Door";
    case State::check:
      return "Check";
    case State::home:
      return "Home";
    case State::sleep:
      return "Sleep";
  }
  return "unknown";
}

bool Status::at_rest() const {
  return state == State::idle || (state == State::hold && substate == 0) ||
         (state == State::door && (substate == 0 || substate == 1));
}

StatusParse parse_status(std::string_view line) {
  StatusParse out;
  if (line.size() < 2 || line.front() != '<' || line.back() != '>') {
    out.error = "not a status report (no <…>): '" + std::string(line) + "'";
    return out;
  }
  const auto fields = split(line.substr(1, line.size() - 2), '|');
  Status s;
  const auto state_parts = split(fields[0], ':');
  const auto state = parse_state(state_parts[0]);
  if (!state || state_parts.size() > 2 ||
      (state_parts.size() == 2 && !parse_int(state_parts[1], s.substate))) {
    out.error = "unknown machine state '" + std::string(fields[0]) + "'";
    return out;
  }
  s.state = *state;
  for (std::size_t i = 1; i < fields.size(); ++i) {
    if (std::string problem = parse_field(fields[i], s); !problem.empty()) {
      out.error = problem;
      return out;
    }
  }
  if (!s.machine_mm && !s.work_mm) {
    out.error = "status report without MPos or WPos: '" + std::string(line) + "'";
    return out;
  }
  out.status = std::move(s);
  return out;
}

std::optional<Eigen::Vector3d> PositionTracker::machine_position(const Status& report) {
  if (report.work_offset_mm) {
    offset_ = report.work_offset_mm;
  }
  if (report.machine_mm) {
    return report.machine_mm;
  }
  if (report.work_mm && offset_) {
    return *report.work_mm + *offset_;
  }
  return std::nullopt;
}

Message classify(std::string_view line) {
  Message m;
  m.text = std::string(line);
  if (line.empty()) {
    m.kind = MessageKind::empty;
  } else if (line == "ok") {
    m.kind = MessageKind::ok;
  } else if (line.rfind("error:", 0) == 0) {
    m.kind = parse_int(line.substr(6), m.code) ? MessageKind::error : MessageKind::other;
  } else if (line.rfind("ALARM:", 0) == 0) {
    m.kind = parse_int(line.substr(6), m.code) ? MessageKind::alarm : MessageKind::other;
  } else if (line.front() == '<') {
    m.kind = MessageKind::status;
  } else if (line.rfind("Grbl ", 0) == 0) {
    m.kind = MessageKind::welcome;
  } else if (line.front() == '[') {
    m.kind = MessageKind::feedback;
  } else if (line.front() == '>') {
    m.kind = MessageKind::startup;
  } else if (line.front() == '$') {
    const std::size_t eq = line.find('=');
    const bool numbered = eq != std::string_view::npos && parse_int(line.substr(1, eq - 1), m.code);
    m.kind = numbered && parse_double(line.substr(eq + 1), m.value) ? MessageKind::setting
                                                                    : MessageKind::other;
  }
  return m;
}

std::optional<double> Settings::get(int number) const {
  const auto it = values.find(number);
  if (it == values.end()) {
    return std::nullopt;
  }
  return it->second;
}

std::vector<std::string> LineReader::feed(std::string_view bytes) {
  std::vector<std::string> lines;
  for (char c : bytes) {
    if (c == '\n') {
      if (!partial_.empty() && partial_.back() == '\r') {
        partial_.pop_back();
      }
      lines.push_back(std::move(partial_));
      partial_.clear();
    } else if (partial_.size() >= max_line_) {
      overlong_ = true;
      partial_.clear();
    } else {
      partial_.push_back(c);
    }
  }
  return lines;
}

StreamWindow::StreamWindow(std::size_t rx_buffer_bytes) : capacity_(rx_buffer_bytes) {
  if (capacity_ == 0) {
    throw std::invalid_argument("StreamWindow: the RX buffer size must be > 0");
  }
}

bool StreamWindow::fits(std::size_t bytes) const {
  return bytes <= capacity_ - in_flight_;
}

void StreamWindow::sent(std::size_t bytes, int tag) {
  if (!fits(bytes)) {
    throw std::logic_error("StreamWindow: a " + std::to_string(bytes) +
                           "-byte line does not fit (" + std::to_string(in_flight_) + " of " +
                           std::to_string(capacity_) + " bytes in flight)");
  }
  in_flight_ += bytes;
  lines_.push_back({bytes, tag});
}

std::optional<int> StreamWindow::answered() {
  if (lines_.empty()) {
    return std::nullopt;
  }
  const Line line = lines_.front();
  lines_.pop_front();
  in_flight_ -= line.bytes;
  return line.tag;
}

void StreamWindow::clear() {
  lines_.clear();
  in_flight_ = 0;
}

}  // namespace easel::robot::grbl
