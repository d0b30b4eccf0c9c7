// `easel`: the command-line front end. Subcommands are registered from their own files
// (commands.hpp).

#include <CLI/CLI.hpp>
#include <iostream>

#include "commands.hpp"
#include "easel/perception/memory_retention.hpp"
#include "easel/pipeline/version.hpp"

int main(int argc, char** argv) {
  // Every command handles images one after another (a server, jobs, evaluations): keep freed
  // image temporaries for the next one instead of faulting in fresh pages each time.
  (void)easel::perception::retain_freed_memory();
  CLI::App app{
      "Easel: a robot painter. It looks at an object through stereo cameras and paints it."};
  app.set_version_flag("--version", std::string("easel ") + easel::kVersion);
  app.require_subcommand(1);
  // `easel --config easel.toml serve`: a TOML/INI file with a section per command ([serve] port =
  // 8080); the command line and the environment win over it.
  app.set_config("--config", "", "TOML/INI file with a [command] section of option values");
  app.allow_config_extras(CLI::config_extras_mode::error);
  int exit_code = 0;
  easel::cli::register_run(app, exit_code);
  easel::cli::register_eval(app, exit_code);
  easel::cli::register_calibrate(app, exit_code);
  easel::cli::register_capture(app, exit_code);
  easel::cli::register_serve(app, exit_code);
  easel::cli::register_submit(app, exit_code);
  easel::cli::register_watch(app, exit_code);
  easel::cli::register_get(app, exit_code);
  easel::cli::register_cancel(app, exit_code);
  easel::cli::register_pause(app, exit_code);
  easel::cli::register_resume(app, exit_code);
  easel::cli::register_arm(app, exit_code);
  return easel::cli::parse_and_run(app, argc, argv, exit_code);
}
