// `easel eval <what> …`: the evaluations are a program of their own, `easel-eval`, installed beside
// `easel` (the product links no peer); this command runs it with the same arguments.

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <vector>

#include "commands.hpp"

namespace easel::cli {
namespace {

std::filesystem::path evaluator_path() {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return (ec ? std::filesystem::path(".") : self.parent_path()) / "easel-eval";
}

}  // namespace

void register_eval(CLI::App& app, int& exit_code) {
  CLI::App* eval = app.add_subcommand(
      "eval", "Evaluate a stage against ground truth and its peers (runs easel-eval)");
  // Everything after `eval`, --help included, is easel-eval's to read.
  eval->prefix_command();
  eval->allow_extras();
  eval->set_help_flag();
  eval->callback([eval, &exit_code] {
    const auto program = evaluator_path();
    std::vector<std::string> args = {"easel eval"};
    for (const auto& a : eval->remaining()) {
      args.push_back(a);
    }
    std::vector<char*> argv;
    argv.reserve(args.size() + 1);
    for (auto& a : args) {
      argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    std::cout.flush();
    ::execv(program.c_str(), argv.data());
    std::cerr << "easel: cannot run " << program.string() << " (" << std::strerror(errno)
              << "): the evaluations are a program of their own, built beside easel\n";
    exit_code = 2;
  });
}

}  // namespace easel::cli
