// `easel-eval <what>`: evaluation programs over folders of data with ground truth. Each prints a
// Markdown table and can write JSON; each runs the peers it is compared with in the same run.
// A program of its own so that the product, `easel`, links no peer (libimagequant, OpenMP, the
// GrabCut and alphamat peers): `easel eval …` runs this binary from beside itself.

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "commands.hpp"
#include "easel/perception/memory_retention.hpp"
#include "easel/pipeline/version.hpp"

namespace easel::cli {
namespace {

int run_eval(int argc, char** argv) {
  // Evaluations handle images one after another: keep freed temporaries for the next one.
  (void)perception::retain_freed_memory();
  CLI::App app{"Evaluate a stage against ground truth and its peers", "easel eval"};
  app.set_version_flag("--version", std::string("easel-eval ") + kVersion);
  app.require_subcommand(1);
  int exit_code = 0;
  register_eval_stereo(app, exit_code);
  register_eval_paint(app, exit_code);
  register_eval_segment(app, exit_code);
  register_eval_colour(app, exit_code);
  register_eval_vision(app, exit_code);
  register_eval_scenes(app, exit_code);
  return parse_and_run(app, argc, argv, exit_code);
}

}  // namespace
}  // namespace easel::cli

int main(int argc, char** argv) {
  try {
    return easel::cli::run_eval(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "easel eval: " << e.what() << "\n";
    return 2;
  }
}
