#include "fake_grbl_machine.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

namespace easel::robot::testing::detail {
namespace {

// The settings the fake starts with ($0 … $132), built on first use.
const std::map<int, double>& default_settings() {
  static const std::map<int, double> defaults{
      {0, 10},     {1, 25},     {2, 0},      {3, 0},     {4, 0},      {5, 0},      {6, 0},
      {10, 1},     {11, 0.010}, {12, 0.002}, {13, 0},    {20, 0},     {21, 0},     {22, 0},
      {23, 0},     {24, 25},    {25, 500},   {26, 250},  {27, 1},     {30, 1000},  {31, 0},
      {32, 0},     {100, 80},   {101, 80},   {102, 80},  {110, 6000}, {111, 6000}, {112, 6000},
      {120, 2000}, {121, 2000}, {122, 2000}, {130, 400}, {131, 300},  {132, 100},
  };
  return defaults;
}

std::string fixed(double v, int decimals = 3) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}

std::string vector_text(const Eigen::Vector3d& v) {
  return fixed(v.x()) + "," + fixed(v.y()) + "," + fixed(v.z());
}

struct Words {
  std::vector<double> g;
  std::map<char, double> values;  ///< X Y Z F P
  std::string error;              ///< "error:N" when the block is refused
};

Words parse_words(const std::string& line) {
  Words w;
  std::size_t i = 0;
  while (i < line.size() && w.error.empty()) {
    const char letter = line[i++];
    if (!std::isalpha(static_cast<unsigned char>(letter))) {
      w.error = "error:1";
      break;
    }
    std::size_t end = i;
    while (end < line.size() && (std::isdigit(static_cast<unsigned char>(line[end])) ||
                                 line[end] == '.' || line[end] == '-' || line[end] == '+')) {
      ++end;
    }
    if (end == i) {
      w.error = "error:2";
      break;
    }
    const double value = std::stod(line.substr(i, end - i));
    i = end;
    if (letter == 'G') {
      w.g.push_back(value);
    } else if (std::string("XYZFP").find(letter) != std::string::npos) {
      if (w.values.count(letter)) {
        w.error = "error:25";
      }
      w.values[letter] = value;
    } else {
      w.error = "error:20";
    }
  }
  return w;
}

}  // namespace

GrblMachine::GrblMachine(const FakeGrblOptions& options)
    : options_(options), settings_(default_settings()) {
  for (const auto& [n, v] : options.settings) {
    settings_[n] = v;
  }
  position_ = planned_end_ = options.start_mm;
  if (options.start_in_alarm) {
    state_ = State::alarm;
  }
}

double GrblMachine::setting(int n) const {
  const auto it = settings_.find(n);
  return it == settings_.end() ? 0.0 : it->second;
}

double GrblMachine::slowest(int first) const {
  return std::min({setting(first), setting(first + 1), setting(first + 2)});
}

bool GrblMachine::moving() const {
  return (state_ == State::run && !planner_.empty()) ||
         (state_ == State::hold && !hold_complete_) || state_ == State::home;
}

void GrblMachine::receive(char c, Clock::time_point now) {
  switch (c) {
    case '?':
      report_pending_ = true;  // more queries before the report are one query
      return;
    case '!':
      feed_hold(now);
      return;
    case '~':
      cycle_start(now);
      return;
    case 0x18:
      soft_reset(now);
      return;
    default:
      break;
  }
  if (rx_.size() >= options_.rx_buffer_bytes) {
    violations.push_back("RX buffer overflow: a byte arrived with all " +
                         std::to_string(options_.rx_buffer_bytes) + " bytes in use (line " +
                         std::to_string(lines_received_ + 1) + ")");
    return;  // GRBL's serial interrupt drops it
  }
  rx_.push_back(c);
  max_rx = std::max(max_rx, rx_.size());
  if (c == '\n') {
    ++lines_received_;
  }
}

void GrblMachine::feed_hold(Clock::time_point now) {
  if (state_ == State::run && !planner_.empty()) {
    state_ = State::hold;
    hold_complete_ = false;
    hold_speed_ = planner_.front().speed_mm_s;
    events.push_back({"feed_hold", now});
  } else if (state_ == State::idle || state_ == State::run) {
    state_ = State::hold;
    hold_complete_ = true;
    hold_speed_ = 0.0;
    events.push_back({"feed_hold", now});
    events.push_back({"hold_complete", now});
  }
}

void GrblMachine::cycle_start(Clock::time_point now) {
  if (state_ != State::hold) {
    return;
  }
  if (!hold_complete_) {
    resume_after_hold_ = true;
    return;
  }
  state_ = planner_.empty() && pending_ == Pending::none ? State::idle : State::run;
  events.push_back({"cycle_start", now});
}

void GrblMachine::flush() {
  for (const Block& b : planner_) {
    moves[b.move].to_mm = b.from + (b.to - b.from).normalized() * b.done_mm;
  }
  planner_.clear();
  rx_.clear();
  pending_ = Pending::none;
  planned_end_ = position_;
  hold_complete_ = false;
  resume_after_hold_ = false;
}

void GrblMachine::soft_reset(Clock::time_point now) {
  const bool was_moving = moving();
  flush();
  report_pending_ = false;
  reports_ = 0;
  feed_mm_min_.reset();
  events.push_back({"reset", now});
  if (was_moving) {
    state_ = State::alarm;
    write_line("ALARM:3");
    events.push_back({"alarm:3", now});
  } else if (state_ != State::alarm) {
    state_ = State::idle;
  }
  output_ += "\r\nGrbl 1.1h ['$' for help]\r\n";
  if (state_ == State::alarm) {
    write_line("[MSG:'$H'|'$X' to unlock]");
  }
}

void GrblMachine::alarm(int code, Clock::time_point now) {
  flush();
  state_ = State::alarm;
  write_line("ALARM:" + std::to_string(code));
  events.push_back({"alarm:" + std::to_string(code), now});
}

void GrblMachine::raise_alarm(int code, Clock::time_point now) {
  alarm(code, now);
}

void GrblMachine::advance(double dt_s, double speed_override, bool use_override) {
  double left_s = dt_s;
  while (left_s > 0.0 && !planner_.empty()) {
    Block& b = planner_.front();
    const double speed = use_override ? speed_override : b.speed_mm_s;
    if (!(speed > 0.0)) {
      return;
    }
    const double length = (b.to - b.from).norm();
    const double remaining = length - b.done_mm;
    if (speed * left_s >= remaining) {
      left_s -= remaining / speed;
      position_ = b.to;
      moves[b.move].completed = true;
      planner_.pop_front();
      continue;
    }
    b.done_mm += speed * left_s;
    position_ = b.from + (b.to - b.from) * (b.done_mm / length);
    left_s = 0.0;
  }
}

void GrblMachine::step_motion(double dt_s, Clock::time_point now) {
  if (state_ == State::run) {
    advance(dt_s, 0.0, false);
    if (planner_.empty() && pending_ == Pending::none) {
      state_ = State::idle;
    }
  } else if (state_ == State::hold && !hold_complete_) {
    const double deceleration = slowest(120);
    const double v_end = std::max(0.0, hold_speed_ - deceleration * dt_s);
    advance(dt_s, 0.5 * (hold_speed_ + v_end), true);
    hold_speed_ = v_end;
    if (hold_speed_ <= 0.0 || planner_.empty()) {
      hold_complete_ = true;
      events.push_back({"hold_complete", now});
      if (resume_after_hold_) {
        resume_after_hold_ = false;
        cycle_start(now);
      }
    }
  }
}

void GrblMachine::step_pending(double dt_s) {
  if (pending_ == Pending::homing) {
    pending_left_s_ -= dt_s;
    if (pending_left_s_ > 0.0) {
      return;
    }
    position_ = planned_end_ = Eigen::Vector3d::Zero();
    state_ = State::idle;
  } else if (pending_ == Pending::dwell) {
    // G4 synchronises: it starts once every motion before it has finished.
    if (!planner_.empty() || state_ == State::hold) {
      return;
    }
    pending_left_s_ -= dt_s;
    if (pending_left_s_ > 0.0) {
      return;
    }
    if (state_ == State::run) {
      state_ = State::idle;
    }
  } else {
    return;
  }
  pending_ = Pending::none;
  // The line that waited is answered and leaves the RX buffer.
  const auto end = std::find(rx_.begin(), rx_.end(), '\n');
  rx_.erase(rx_.begin(), end == rx_.end() ? end : end + 1);
  write_line("ok");
}

void GrblMachine::step(double dt_s, Clock::time_point now) {
  sim_time_ += dt_s;
  step_motion(dt_s, now);
  step_pending(dt_s);
  run_lines(now);
  if (report_pending_) {
    report_pending_ = false;
    report();
  }
}

void GrblMachine::run_lines(Clock::time_point now) {
  while (pending_ == Pending::none) {
    const auto end = std::find(rx_.begin(), rx_.end(), '\n');
    if (end == rx_.end()) {
      return;
    }
    std::string line(rx_.begin(), end);
    if (!line.empty() && line.back() == '\r') {
      line.pop_back();
    }
    if (execute(line, now) == Outcome::wait) {
      return;
    }
    if (pending_ != Pending::none) {
      return;  // answered when it completes
    }
    // Answered: its bytes leave the RX buffer (erase only what is still there after an alarm).
    const auto again = std::find(rx_.begin(), rx_.end(), '\n');
    if (again != rx_.end()) {
      rx_.erase(rx_.begin(), again + 1);
    }
  }
}

GrblMachine::Outcome GrblMachine::execute(const std::string& raw, Clock::time_point now) {
  std::string line;
  for (char c : raw) {
    if (c != ' ') {
      line.push_back(static_cast<char>(std::toupper(static_cast<unsigned char>(c))));
    }
  }
  if (raw.size() > 79) {
    lines.push_back(raw);
    write_line("error:11");
    return Outcome::answered;
  }
  if (line.empty()) {
    lines.push_back(raw);
    write_line("ok");
    return Outcome::answered;
  }
  const Outcome outcome = line.front() == '$' ? execute_system(line) : execute_gcode(line, now);
  if (outcome == Outcome::answered) {
    lines.push_back(raw);
  }
  return outcome;
}

GrblMachine::Outcome GrblMachine::execute_system(const std::string& line) {
  if (line == "$$") {
    if (state_ != State::idle && state_ != State::alarm) {
      write_line("error:8");
      return Outcome::answered;
    }
    for (const auto& [n, v] : settings_) {
      std::string text = "$";
      text.append(std::to_string(n))
          .append("=")
          .append(v == std::floor(v) ? fixed(v, 0) : fixed(v));
      write_line(text);
    }
    write_line("ok");
  } else if (line == "$H") {
    if (setting(22) == 0.0) {
      write_line("error:5");
    } else {
      state_ = State::home;
      pending_ = Pending::homing;
      pending_left_s_ = 0.5;
    }
  } else if (line == "$X") {
    if (state_ == State::alarm) {
      write_line("[MSG:Caution: Unlocked]");
      state_ = State::idle;
    }
    write_line("ok");
  } else {
    write_line("error:3");
  }
  return Outcome::answered;
}

void GrblMachine::hold_button(bool pressed, Clock::time_point now) {
  if (pressed) {
    if (pins_.find('H') == std::string::npos) {
      pins_ += 'H';
    }
    feed_hold(now);
  } else {
    pins_.erase(std::remove(pins_.begin(), pins_.end(), 'H'), pins_.end());
  }
}

GrblMachine::Outcome GrblMachine::execute_gcode(const std::string& line, Clock::time_point now) {
  if (state_ == State::alarm) {
    write_line("error:9");
    return Outcome::answered;
  }
  if (!refused_text_.empty() && line.find(refused_text_) != std::string::npos) {
    write_line("error:" + std::to_string(refused_code_));
    return Outcome::answered;
  }
  Words w = parse_words(line);
  bool machine = false;
  bool dwell = false;
  std::optional<bool> rapid;
  for (double g : w.g) {
    if (g == 0.0 || g == 1.0) {
      if (rapid) {
        w.error = "error:21";
      }
      rapid = g == 0.0;
    } else if (g == 4.0) {
      dwell = true;
    } else if (g == 53.0) {
      machine = true;
    } else if (g != 21.0 && g != 90.0 && g != 94.0) {
      w.error = "error:20";
    }
  }
  const bool axes = w.values.count('X') || w.values.count('Y') || w.values.count('Z');
  if (w.error.empty() && dwell && !w.values.count('P')) {
    w.error = "error:28";
  }
  const bool use_rapid = rapid.value_or(rapid_mode_);
  const std::optional<double> feed = w.values.count('F') ? w.values['F'] : feed_mm_min_;
  if (w.error.empty() && axes && !use_rapid && !feed) {
    w.error = "error:22";
  }
  if (!w.error.empty()) {
    write_line(w.error);
    return Outcome::answered;
  }
  if (dwell) {
    pending_ = Pending::dwell;
    pending_left_s_ = w.values['P'];
    return Outcome::answered;
  }
  if (axes && planner_.size() >= options_.planner_blocks) {
    return Outcome::wait;
  }
  feed_mm_min_ = feed;
  rapid_mode_ = use_rapid;
  if (!axes) {
    write_line("ok");
    return Outcome::answered;
  }
  Eigen::Vector3d target = planned_end_;
  const Eigen::Vector3d offset = machine ? Eigen::Vector3d::Zero() : options_.work_offset_mm;
  for (int a = 0; a < 3; ++a) {
    const char letter = static_cast<char>('X' + a);
    if (w.values.count(letter)) {
      target[a] = w.values[letter] + offset[a];
    }
  }
  if (setting(20) != 0.0) {
    for (int a = 0; a < 3; ++a) {
      if (target[a] > 0.0 || target[a] < -setting(130 + a)) {
        alarm(2, now);
        return Outcome::answered;
      }
    }
  }
  const double rate = use_rapid ? slowest(110) : std::min(*feed, slowest(110));
  moves.push_back({planned_end_, target, use_rapid ? slowest(110) : *feed, use_rapid, false});
  planner_.push_back({planned_end_, target, rate / 60.0, moves.size() - 1});
  planned_end_ = target;
  if (state_ == State::idle) {
    state_ = State::run;
    events.push_back({"running", now});
  }
  write_line("ok");
  return Outcome::answered;
}

void GrblMachine::report() {
  const bool mpos = (static_cast<int>(setting(10)) & 1) != 0;
  std::string s = "<" + state_text();
  s += mpos ? "|MPos:" + vector_text(position_)
            : "|WPos:" + vector_text(position_ - options_.work_offset_mm);
  if ((static_cast<int>(setting(10)) & 2) != 0) {
    const auto blocks =
        options_.planner_blocks - 1 - std::min(planner_.size(), options_.planner_blocks - 1);
    s += "|Bf:" + std::to_string(blocks) + "," +
         std::to_string(options_.rx_buffer_bytes - rx_.size());
  }
  const bool running = state_ == State::run && !planner_.empty();
  s += "|FS:" + fixed(running ? planner_.front().speed_mm_s * 60.0 : 0.0, 0) + ",0";
  if (!pins_.empty()) {
    s += "|Pn:" + pins_;
  }
  if (reports_ % 10 == 0) {
    s += "|WCO:" + vector_text(options_.work_offset_mm);
  }
  ++reports_;
  write_line(s + ">");
}

std::string GrblMachine::state_text() const {
  switch (state_) {
    case State::idle:
      return "Idle";
    case State::run:
      return "Run";
    case State::hold:
      return hold_complete_ ? "Hold:0" : "Hold:1";
    case State::alarm:
      return "Alarm";
    case State::home:
      return "Home";
  }
  return "Idle";
}

std::string GrblMachine::take_output() {
  std::string out;
  out.swap(output_);
  return out;
}

}  // namespace easel::robot::testing::detail
