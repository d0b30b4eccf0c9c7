// `easel watch <id>`: follows a job on a server with a progress bar (from its WebSocket events)
// and exits with the job's outcome: 0 succeeded, 1 failed, 3 cancelled or interrupted, 2 error.

#include <unistd.h>

#include <iostream>

#include "api_client.hpp"
#include "commands.hpp"
#include "progress_printer.hpp"

namespace easel::cli {
namespace {

int outcome_code(const std::string& state) {
  if (state == "succeeded") return 0;
  if (state == "failed") return 1;
  return 3;  // cancelled, interrupted
}

bool is_terminal(const std::string& state) {
  return state == "succeeded" || state == "failed" || state == "cancelled" ||
         state == "interrupted";
}

pipeline::StageStatus stage_status(const std::string& s) {
  using pipeline::StageStatus;
  if (s == "running") return StageStatus::running;
  if (s == "succeeded") return StageStatus::succeeded;
  if (s == "failed") return StageStatus::failed;
  if (s == "skipped") return StageStatus::skipped;
  return StageStatus::pending;
}

int report(const nlohmann::json& job) {
  const std::string state = job.at("state");
  if (job.contains("alarm"))
    std::cerr << "easel: ALARM: " << job.at("alarm").get<std::string>() << "\n";
  std::cerr << "easel: job " << job.at("id").get<std::string>() << " " << state;
  if (job.contains("error")) std::cerr << ": " << job.at("error").get<std::string>();
  std::cerr << "\n";
  return outcome_code(state);
}

struct WatchArgs {
  ClientArgs client;
  std::string id;
};

}  // namespace

int watch_job(const ApiClient& client, const std::string& id) {
  const std::string self = "/v1/jobs/" + id;
  const auto job = client.get_json(self);
  if (is_terminal(job.at("state"))) return report(job);
  ProgressPrinter printer(stderr, ::isatty(STDERR_FILENO) != 0);
  // From seq 0: the bar starts where the job is, and no event between the GET and the stream is
  // missed.
  client.follow_events(self + "/events?since=0", [&](const nlohmann::json& e) {
    const std::string type = e.at("type");
    if (type == "stage") {
      pipeline::StageEvent s;
      s.stage = e.at("stage");
      s.index = e.at("index");
      s.count = e.at("count");
      s.status = stage_status(e.at("status"));
      s.ms = e.value("ms", 0.0);
      s.artifacts = e.value("artifacts", std::vector<std::string>{});
      s.message = e.value("message", "");
      printer.on_stage(s);
    } else if (type == "progress") {
      printer.on_progress(e.at("stage"), e.at("fraction"), e.value("message", ""));
    } else if (type == "log") {
      const std::string level = e.value("level", "info");
      printer.on_log(level == "error"     ? pipeline::LogLevel::error
                     : level == "warning" ? pipeline::LogLevel::warning
                                          : pipeline::LogLevel::info,
                     e.value("message", ""));
    } else if (type == "job") {
      const std::string state = e.at("state");
      if (state == "paused") std::cerr << "\neasel: paused\n";
      if (is_terminal(state)) return false;
    } else if (type == "resync") {
      // Events were discarded: the job itself says where it is.
      if (is_terminal(client.get_json(self).at("state"))) return false;
    }
    return true;
  });
  return report(client.get_json(self));
}

void register_watch(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<WatchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "watch", "Follow a job on a server with a progress bar; exit with its outcome");
  cmd->add_option("id", args->id, "Job id")->required();
  add_client_options(*cmd, args->client);
  cmd->footer("Exit codes: 0 succeeded, 1 failed, 3 cancelled or interrupted, 2 error.");
  cmd->callback([args, &exit_code] {
    exit_code = run_client_command([&] { return watch_job(args->client.client(), args->id); });
  });
}

}  // namespace easel::cli
