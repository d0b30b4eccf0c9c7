#pragma once
// Running the real `easel` binary from the CLI integration tests, and the bundled sample's files.

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

#include "easel/testing/test_support.hpp"

namespace easel::testing::cli {

/// The `easel` binary under test (tests/CMakeLists.txt generates its definition).
const char* cli_path();

struct Outcome {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

/// Runs a shell command line, stdout and stderr together.
inline Outcome run_shell(const std::string& command_line) {
  const std::string cmd = command_line + " 2>&1";
  Outcome o;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (pipe == nullptr) return o;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe) != nullptr)
    o.output += buf.data();
  const int status = ::pclose(pipe);
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return o;
}

inline Outcome run_cli(const std::string& args) {
  return run_shell(std::string(cli_path()) + " " + args);
}

inline std::string sample(const std::string& name) {
  return (source_dir() / "assets/samples/vase" / name).string();
}

inline std::string sample_pair() {
  return sample("left.jpg") + " " + sample("right.jpg");
}

/// The stereo pair, the empty-scene pair and the calibration, as `easel run` arguments.
inline std::string full_sample_args() {
  return sample_pair() + " --background-left " + sample("background_left.jpg") +
         " --background-right " + sample("background_right.jpg") + " --calibration " +
         sample("stereo.yml");
}

}  // namespace easel::testing::cli
