// `easel run`: one job from a stereo pair to a painting, written to a job directory.

#include <unistd.h>

#include <csignal>
#include <iostream>

#include "commands.hpp"
#include "easel/pipeline/arm.hpp"
#include "easel/pipeline/errors.hpp"
#include "easel/pipeline/job.hpp"
#include "progress_printer.hpp"

namespace easel::cli {
namespace {

struct RunArgs {
  std::string left, right, background_left, background_right, calibration, params, out;
  std::string arm = "model";
  bool force = false;
  bool no_resume = false;
};

std::atomic<bool> g_cancel{false};
extern "C" void on_interrupt(int /*sig*/) {
  g_cancel.store(true);
}

int run(const RunArgs& a) {
  pipeline::JobInputs in;
  in.left = a.left;
  in.right = a.right;
  if (!a.background_left.empty()) in.background_left = a.background_left;
  if (!a.background_right.empty()) in.background_right = a.background_right;
  if (!a.calibration.empty()) in.calibration = a.calibration;
  try {
    if (!a.params.empty()) in.params = pipeline::load_params_file(a.params);
    pipeline::RunOptions opts;
    try {
      opts.arm = pipeline::make_arm(a.arm);
    } catch (const std::exception& e) {
      std::cerr << "easel: --arm: " << e.what() << "\n";
      return 2;
    }
    opts.force = a.force;
    opts.resume = !a.no_resume;
    opts.cancel = &g_cancel;
    (void)std::signal(SIGINT, on_interrupt);
    auto stages = pipeline::default_stages();
    ProgressPrinter printer(stderr, ::isatty(STDERR_FILENO) != 0);
    const auto result = pipeline::run_job(in, stages, a.out, printer, opts);
    if (!result.succeeded) {
      std::cerr << "easel: " << result.error << "\n";
      return 1;
    }
    std::cerr << "easel: job finished; artifacts and manifest.json in " << a.out << "\n";
    return 0;
  } catch (const pipeline::InputError& e) {
    std::cerr << "easel: " << e.what() << "\n";
  } catch (const pipeline::ParamError& e) {
    std::cerr << "easel: " << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "easel: " << e.what() << "\n";
  }
  return 2;
}

}  // namespace

void register_run(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "Run a painting job on a stereo pair");
  cmd->add_option("left", args->left, "Left image of the stereo pair")->required();
  cmd->add_option("right", args->right, "Right image of the stereo pair")->required();
  cmd->add_option("--background-left", args->background_left, "Left image of the empty scene");
  cmd->add_option("--background-right", args->background_right, "Right image of the empty scene");
  cmd->add_option("--calibration", args->calibration, "Stereo calibration (OpenCV YAML)");
  cmd->add_option("--params", args->params, "Parameters: JSON object of stage sections");
  cmd->add_option("--out", args->out, "Job directory to write (created)")->required();
  cmd->add_option("--arm", args->arm, "What paints the plan: " + pipeline::arm_spec_help())
      ->capture_default_str();
  cmd->add_flag("--force", args->force, "Replace the job directory when it is not resumed");
  cmd->add_flag("--no-resume", args->no_resume,
                "Start from the first stage even if the job directory holds this job");
  cmd->callback([args, &exit_code] { exit_code = run(*args); });
}

}  // namespace easel::cli
