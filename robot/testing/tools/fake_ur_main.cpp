// easel_fake_ur: the fake UR controller of the robot tests as a process, so a test can point a real
// `easel serve --arm ur://…` at it and cut the link from outside (tests/fault/fault_injection.py,
// test arm-link). A test tool: built with the tests, never installed.
//
//   easel_fake_ur [--time-scale X] [--ports DASHBOARD,SECONDARY,RTDE]
//
// Prints {"dashboard": D, "secondary": S, "rtde": R} on one line once it listens, then reads
// commands from stdin, one per line, answering each with one JSON line:
//   drop MS   close every connection (the program's own sockets too), refuse new ones for MS
//             milliseconds (the program keeps running, as on a real controller, until its
//             watchdog stops it or it finds its socket closed)
//   status    moves received / completed, programs, whether one runs, watchdog trips, faults
//             fired, simulated time, last script error, textmsg count and the last one
//   quit      (or end of input) exit
// Killing it (SIGKILL) and starting it again on the same --ports is a controller reboot.

#include <charconv>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "easel/robot/testing/fake_ur_controller.hpp"

namespace {

using easel::robot::testing::FakeUrController;
using easel::robot::testing::FakeUrOptions;

std::uint16_t port_number(const std::string& text) {
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || value > 65535) {
    throw std::invalid_argument("--ports: '" + text + "' is not a port number");
  }
  return static_cast<std::uint16_t>(value);
}

FakeUrOptions parse_args(const std::vector<std::string>& args) {
  FakeUrOptions o;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (i + 1 >= args.size()) throw std::invalid_argument(a + ": needs a value");
    const std::string& value = args[++i];
    if (a == "--time-scale") {
      o.time_scale = std::stod(value);
      if (!(o.time_scale > 0.0)) throw std::invalid_argument("--time-scale must be > 0");
    } else if (a == "--ports") {
      std::vector<std::string> parts;
      std::stringstream in(value);
      for (std::string p; std::getline(in, p, ',');)
        parts.push_back(p);
      if (parts.size() != 3) throw std::invalid_argument("--ports: expected D,S,R");
      o.ports = {port_number(parts[0]), port_number(parts[1]), port_number(parts[2])};
    } else {
      throw std::invalid_argument("unknown option '" + a + "'");
    }
  }
  return o;
}

nlohmann::json status_of(const FakeUrController& fake) {
  int completed = 0;
  const auto moves = fake.moves();
  for (const auto& m : moves)
    completed += m.completed ? 1 : 0;
  const auto messages = fake.messages();
  return {{"moves", moves.size()},
          {"completed_moves", completed},
          {"programs", fake.programs().size()},
          {"program_running", fake.program_running()},
          {"watchdog_trips", fake.watchdog_trips().size()},
          {"faults", fake.fault_count()},
          {"sim_time_s", fake.sim_time()},
          {"last_script_error", fake.last_script_error()},
          {"messages", messages.size()},
          {"last_message", messages.empty() ? std::string() : messages.back()}};
}

}  // namespace

int main(int argc, char** argv) {
  FakeUrOptions options;
  try {
    options = parse_args(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "easel_fake_ur: %s\n", e.what());
    return 2;
  }
  try {
    FakeUrController fake(options);
    const auto ports = fake.ports();
    std::cout << nlohmann::json{{"dashboard", ports.dashboard},
                                {"secondary", ports.secondary},
                                {"rtde", ports.rtde}}
                     .dump()
              << std::endl;
    for (std::string line; std::getline(std::cin, line);) {
      std::istringstream in(line);
      std::string command;
      in >> command;
      if (command == "quit") break;
      if (command == "drop") {
        long ms = -1;
        if (!(in >> ms) || ms < 0) {
          std::cout << R"({"error":"drop needs a non-negative number of milliseconds"})"
                    << std::endl;
          continue;
        }
        fake.drop_links(std::chrono::milliseconds(ms));
        std::cout << nlohmann::json{{"dropped_for_ms", ms}}.dump() << std::endl;
      } else if (command == "status") {
        std::cout << status_of(fake).dump() << std::endl;
      } else if (!command.empty()) {
        std::cout << nlohmann::json{{"error", "unknown command '" + command + "'"}}.dump()
                  << std::endl;
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "easel_fake_ur: %s\n", e.what());
    return 1;
  }
  return 0;
}
