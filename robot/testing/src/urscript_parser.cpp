#include <cstdlib>
#include <stdexcept>
#include <string>

#include "easel/robot/testing/fake_ur_controller.hpp"

namespace easel::robot::testing {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

[[noreturn]] void bad(int line, const std::string& text, const std::string& why) {
  throw std::invalid_argument("URScript line " + std::to_string(line) + " '" + text + "': " + why);
}

double number_at(const std::string& s, std::size_t& pos, int line) {
  const char* begin = s.c_str() + pos;
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  if (end == begin) bad(line, s, "number expected at column " + std::to_string(pos));
  pos += static_cast<std::size_t>(end - begin);
  return v;
}

void expect(const std::string& s, std::size_t& pos, const std::string& token, int line) {
  while (pos < s.size() && s[pos] == ' ')
    ++pos;
  if (s.compare(pos, token.size(), token) != 0) bad(line, s, "expected '" + token + "'");
  pos += token.size();
  while (pos < s.size() && s[pos] == ' ')
    ++pos;
}

std::array<double, 6> pose_at(const std::string& s, std::size_t& pos, int line) {
  expect(s, pos, "p[", line);
  std::array<double, 6> p{};
  for (int i = 0; i < 6; ++i) {
    if (i > 0) expect(s, pos, ",", line);
    p[static_cast<std::size_t>(i)] = number_at(s, pos, line);
  }
  expect(s, pos, "]", line);
  return p;
}

// ", a=1.2, v=0.05, r=0.001)" → v and r (a and t accepted and ignored).
void keyword_args(const std::string& s, std::size_t& pos, int line, ScriptInstruction& ins) {
  while (true) {
    while (pos < s.size() && s[pos] == ' ')
      ++pos;
    if (pos < s.size() && s[pos] == ')') {
      ++pos;
      return;
    }
    expect(s, pos, ",", line);
    if (pos + 1 >= s.size() || s[pos + 1] != '=') bad(line, s, "keyword argument expected");
    const char key = s[pos];
    pos += 2;
    const double v = number_at(s, pos, line);
    if (key == 'v') {
      ins.speed = v;
    } else if (key == 'r') {
      ins.blend_m = v;
    } else if (key != 'a' && key != 't') {
      bad(line, s, std::string("unknown keyword '") + key + "'");
    }
  }
}

}  // namespace

std::vector<ScriptInstruction> parse_urscript(const std::string& script) {
  std::vector<ScriptInstruction> out;
  std::size_t start = 0;
  int line_no = 0;
  bool in_def = false, ended = false;
  while (start <= script.size()) {
    auto nl = script.find('\n', start);
    if (nl == std::string::npos) nl = script.size();
    const std::string raw = script.substr(start, nl - start);
    start = nl + 1;
    ++line_no;
    const std::string s = trim(raw);
    if (s.empty() || s[0] == '#') continue;
    if (ended) bad(line_no, s, "statement after the program's end");
    if (!in_def) {
      if (s.rfind("def ", 0) != 0 || s.size() < 7 || s.substr(s.size() - 3) != "():") {
        bad(line_no, s, "a program must start with 'def name():'");
      }
      in_def = true;
      continue;
    }
    if (s == "end") {
      ended = true;
      continue;
    }
    ScriptInstruction ins;
    std::size_t pos = 0;
    if (s.rfind("set_tcp(", 0) == 0) {
      pos = 8;
      ins.kind = ScriptInstruction::Kind::set_tcp;
      ins.pose = pose_at(s, pos, line_no);
      expect(s, pos, ")", line_no);
    } else if (s.rfind("write_output_integer_register(", 0) == 0) {
      pos = 30;
      ins.kind = ScriptInstruction::Kind::write_register;
      const double index = number_at(s, pos, line_no);
      expect(s, pos, ",", line_no);
      const double value = number_at(s, pos, line_no);
      expect(s, pos, ")", line_no);
      // e-Series: 0–23 for fieldbus and PLC, 24–47 for RTDE clients.
      if (!(index >= 0 && index <= 47)) bad(line_no, s, "register index out of 0..47");
      if (!(value >= -2147483648.0 && value <= 2147483647.0))
        bad(line_no, s, "register value out of int32");
      ins.register_index = static_cast<int>(index);
      ins.register_value = static_cast<std::int32_t>(value);
    } else if (s.rfind("rtde_set_watchdog(\"", 0) == 0) {
      // rtde_set_watchdog("input_int_register_24", 4.000000, "stop")
      pos = 19;
      const auto name_end = s.find('"', pos);
      if (name_end == std::string::npos) bad(line_no, s, "unterminated variable name");
      ins.kind = ScriptInstruction::Kind::watchdog;
      ins.watchdog_input = s.substr(pos, name_end - pos);
      pos = name_end + 1;
      expect(s, pos, ",", line_no);
      ins.watchdog_hz = number_at(s, pos, line_no);
      expect(s, pos, ",", line_no);
      while (pos < s.size() && s[pos] == ' ')
        ++pos;
      if (s.compare(pos, 7, "\"stop\")") == 0) {
        pos += 7;
      } else if (s.compare(pos, 8, "\"pause\")") == 0) {
        ins.watchdog_stops = false;
        pos += 8;
      } else {
        bad(line_no, s, "watchdog action must be \"stop\" or \"pause\"");
      }
      if (!(ins.watchdog_hz > 0.0)) bad(line_no, s, "watchdog frequency must be > 0");
    } else if (s.rfind("stopj(", 0) == 0) {
      pos = 6;
      ins.kind = ScriptInstruction::Kind::stopj;
      if (!(number_at(s, pos, line_no) > 0.0)) bad(line_no, s, "stopj needs a deceleration > 0");
      expect(s, pos, ")", line_no);
    } else if (s.rfind("sleep(", 0) == 0) {
      pos = 6;
      ins.kind = ScriptInstruction::Kind::sleep;
      ins.sleep_s = number_at(s, pos, line_no);
      expect(s, pos, ")", line_no);
      if (!(ins.sleep_s >= 0.0 && ins.sleep_s <= 3600.0)) bad(line_no, s, "sleep out of 0..3600 s");
    } else if (s.rfind("movel(pose_trans(get_actual_tcp_pose(),", 0) == 0) {
      pos = 39;
      ins.kind = ScriptInstruction::Kind::lift;
      ins.pose = pose_at(s, pos, line_no);
      expect(s, pos, ")", line_no);
      keyword_args(s, pos, line_no, ins);
    } else if (s.rfind("movel(", 0) == 0 || s.rfind("movej(", 0) == 0) {
      ins.kind = s[4] == 'l' ? ScriptInstruction::Kind::movel : ScriptInstruction::Kind::movej;
      pos = 6;
      ins.pose = pose_at(s, pos, line_no);
      keyword_args(s, pos, line_no, ins);
    } else {
      bad(line_no, s, "statement not supported by the fake controller");
    }
    if (pos != s.size()) bad(line_no, s, "trailing characters");
    if ((ins.kind == ScriptInstruction::Kind::movel || ins.kind == ScriptInstruction::Kind::movej ||
         ins.kind == ScriptInstruction::Kind::lift) &&
        !(ins.speed > 0.0)) {
      bad(line_no, s, "a move needs a speed v > 0");
    }
    out.push_back(ins);
  }
  if (!in_def || !ended)
    throw std::invalid_argument("URScript: program is not a complete def … end block");
  return out;
}

}  // namespace easel::robot::testing
