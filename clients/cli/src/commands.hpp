#pragma once
// Each subcommand of `easel` lives in its own file and registers itself on the app here.
// A command's callback sets the process exit code through `exit_code`.

#include <CLI/CLI.hpp>

namespace easel::cli {

void register_run(CLI::App& app, int& exit_code);
void register_eval(CLI::App& app, int& exit_code);
void register_calibrate(CLI::App& app, int& exit_code);
void register_calibrate_colour(CLI::App& calibrate, int& exit_code);
void register_capture(CLI::App& app, int& exit_code);
void register_eval_stereo(CLI::App& eval, int& exit_code);
void register_eval_paint(CLI::App& eval, int& exit_code);
void register_eval_segment(CLI::App& eval, int& exit_code);
void register_eval_colour(CLI::App& eval, int& exit_code);
void register_eval_vision(CLI::App& eval, int& exit_code);
void register_eval_scenes(CLI::App& eval, int& exit_code);
void register_serve(CLI::App& app, int& exit_code);
void register_submit(CLI::App& app, int& exit_code);
void register_watch(CLI::App& app, int& exit_code);
void register_get(CLI::App& app, int& exit_code);
void register_cancel(CLI::App& app, int& exit_code);
void register_pause(CLI::App& app, int& exit_code);
void register_resume(CLI::App& app, int& exit_code);
void register_arm(CLI::App& app, int& exit_code);

}  // namespace easel::cli
