#pragma once
// Each subcommand of `easel` lives in its own file and registers itself on the app here.
// A command's callback sets the process exit code through `exit_code`.

#include <CLI/CLI.hpp>
#include <cmath>
#include <string>

namespace easel::cli {

/// A finite number above 0 (or at least 0), refused in words: CLI11's PositiveNumber and
/// NonNegativeNumber print the bounds of a double's range.
inline CLI::Validator number_above(double floor, bool inclusive) {
  return {[floor, inclusive](std::string& text) -> std::string {
            double v = 0.0;
            const bool ok = CLI::detail::lexical_cast(text, v) && std::isfinite(v) &&
                            (inclusive ? v >= floor : v > floor);
            if (ok) return {};
            return "must be a number " + std::string(inclusive ? ">= " : "> ") +
                   (floor == 0.0 ? "0" : std::to_string(floor)) + ", not '" + text + "'";
          },
          inclusive ? "NUMBER>=0" : "NUMBER>0"};
}
inline CLI::Validator positive_number() {
  return number_above(0.0, false);
}
inline CLI::Validator non_negative_number() {
  return number_above(0.0, true);
}

/// Parses the command line and runs the chosen command; the process's exit status. CLI11's own
/// codes (105, 106, ...) differ by kind of error; the project's are 0 for --help/--version and 2
/// for every error in what was asked, else what the command set in `exit_code`.
inline int parse_and_run(CLI::App& app, int argc, char** argv, const int& exit_code) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // CLI11 prints the message
  }
  return exit_code;
}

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
