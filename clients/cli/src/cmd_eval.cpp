// `easel eval <what>`: evaluation programs over folders of data with ground truth. Each prints a
// Markdown table and can write JSON; each runs the peers it is compared with in the same run.

#include "commands.hpp"

namespace easel::cli {

void register_eval(CLI::App& app, int& exit_code) {
  CLI::App* eval =
      app.add_subcommand("eval", "Evaluate a stage against ground truth and its peers");
  eval->require_subcommand(1);
  (void)exit_code;  // each evaluation registers below and sets it
  register_eval_stereo(*eval, exit_code);
  register_eval_paint(*eval, exit_code);
  register_eval_segment(*eval, exit_code);
  register_eval_colour(*eval, exit_code);
  register_eval_vision(*eval, exit_code);
  register_eval_scenes(*eval, exit_code);
}

}  // namespace easel::cli
