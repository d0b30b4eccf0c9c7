// `easel resume <id>`: resume a paused job on a server; prints the job's state.

#include <iostream>

#include "api_client.hpp"
#include "commands.hpp"

namespace easel::cli {

void register_resume(CLI::App& app, int& exit_code) {
  struct Args {
    ClientArgs client;
    std::string id;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("resume", "Resume a paused job on a server");
  cmd->add_option("id", args->id, "Job id")->required();
  add_client_options(*cmd, args->client);
  cmd->callback([args, &exit_code] {
    exit_code = run_client_command([&] {
      const auto r = args->client.client().request("POST", "/v1/jobs/" + args->id + ":resume");
      const auto job = nlohmann::json::parse(r.body);
      std::cout << job.at("state").get<std::string>()
                << (r.status == 202 ? " (resume requested)" : "") << std::endl;
      return 0;
    });
  });
}

}  // namespace easel::cli
