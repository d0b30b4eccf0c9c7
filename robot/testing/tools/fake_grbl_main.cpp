// easel_fake_grbl: the fake GRBL 1.1 controller of the robot tests as a process, so that a real
// `easel run` / `easel serve --arm grbl+tcp://127.0.0.1:PORT?studio=…` can paint on it and a
// script can measure it from outside. A test tool: built with the tests, never installed.
//
//   easel_fake_grbl [--time-scale X] [--port P] [--set N=VALUE]...
//
// --set changes a $N setting from the fake's defaults (e.g. --set 130=600 for 600 mm of X travel).
//
// Prints {"port": P} on one line once it listens, then reads commands from stdin, one per line,
// answering each with one JSON line:
//   status    state, position, lines received, moves (completed), RX buffer high-water mark and
//             every violation (an RX overflow), connections, simulated time, and the real-time
//             events with their CLOCK_MONOTONIC time in ns (steady_clock, comparable with another
//             process's monotonic clock on the same machine)
//   drop N MS close the link once N more lines have arrived, refuse connections for MS ms
//   quit      (or end of input) exit

#include <charconv>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "easel/robot/testing/fake_grbl.hpp"

namespace {

using easel::robot::testing::FakeGrbl;
using easel::robot::testing::FakeGrblOptions;

FakeGrblOptions parse_args(const std::vector<std::string>& args) {
  FakeGrblOptions o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (i + 1 >= args.size()) {
      throw std::invalid_argument(a + ": needs a value");
    }
    const std::string& value = args[++i];
    if (a == "--time-scale") {
      o.time_scale = std::stod(value);
      if (!(o.time_scale > 0.0)) {
        throw std::invalid_argument("--time-scale must be > 0");
      }
    } else if (a == "--port") {
      unsigned port = 0;
      const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), port);
      if (ec != std::errc() || end != value.data() + value.size() || port > 65535) {
        throw std::invalid_argument("--port: '" + value + "' is not a port number");
      }
      o.port = static_cast<std::uint16_t>(port);
    } else if (a == "--set") {
      const auto eq = value.find('=');
      int number = 0;
      const auto [end, ec] = std::from_chars(value.data(), value.data() + eq, number);
      if (eq == std::string::npos || ec != std::errc() || end != value.data() + eq) {
        throw std::invalid_argument("--set: '" + value + "' is not N=VALUE");
      }
      o.settings[number] = std::stod(value.substr(eq + 1));
    } else {
      throw std::invalid_argument("unknown option '" + a + "'");
    }
  }
  return o;
}

nlohmann::json status_of(const FakeGrbl& fake) {
  const auto moves = fake.moves();
  int completed = 0;
  for (const auto& m : moves) {
    completed += m.completed ? 1 : 0;
  }
  nlohmann::json events = nlohmann::json::array();
  for (const auto& e : fake.events()) {
    const auto ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(e.at.time_since_epoch()).count();
    events.push_back({{"what", e.what}, {"monotonic_ns", ns}});
  }
  const Eigen::Vector3d p = fake.position_mm();
  return {{"state", fake.state()},           {"position_mm", {p.x(), p.y(), p.z()}},
          {"lines", fake.lines().size()},    {"moves", moves.size()},
          {"completed_moves", completed},    {"max_rx_fill", fake.max_rx_fill()},
          {"violations", fake.violations()}, {"connections", fake.connections()},
          {"sim_time_s", fake.sim_time_s()}, {"events", events}};
}

}  // namespace

int main(int argc, char** argv) {
  FakeGrblOptions options;
  try {
    options = parse_args(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "easel_fake_grbl: %s\n", e.what());
    return 2;
  }
  try {
    FakeGrbl fake(options);
    std::cout << nlohmann::json{{"port", fake.port()}}.dump() << std::endl;
    for (std::string line; std::getline(std::cin, line);) {
      std::istringstream in(line);
      std::string command;
      in >> command;
      if (command == "quit") {
        break;
      }
      if (command == "status") {
        std::cout << status_of(fake).dump() << std::endl;
      } else if (command == "drop") {
        long lines = -1;
        long ms = -1;
        if (!(in >> lines >> ms) || lines < 0 || ms < 0) {
          std::cout << R"({"error":"drop needs a number of lines and of milliseconds"})"
                    << std::endl;
          continue;
        }
        fake.drop_link_after_lines(static_cast<int>(lines), std::chrono::milliseconds(ms));
        std::cout << nlohmann::json{{"drop_after_lines", lines}, {"refuse_ms", ms}}.dump()
                  << std::endl;
      } else if (!command.empty()) {
        std::cout << nlohmann::json{{"error", "unknown command '" + command + "'"}}.dump()
                  << std::endl;
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "easel_fake_grbl: %s\n", e.what());
    return 1;
  }
  return 0;
}
