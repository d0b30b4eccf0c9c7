// `easel get <id> <artifact> [-o file]`: downloads one artifact of a job ("-o -": stdout).

#include <fstream>
#include <iostream>

#include "api_client.hpp"
#include "commands.hpp"

namespace easel::cli {
namespace {

struct GetArgs {
  ClientArgs client;
  std::string id, artifact, out;
};

int get(const GetArgs& a) {
  const auto r = a.client.client().request("GET", "/v1/jobs/" + a.id + "/artifacts/" + a.artifact);
  if (a.out == "-") {
    std::cout.write(r.body.data(), static_cast<std::streamsize>(r.body.size()));
    std::cout.flush();
    return 0;
  }
  const std::string path = a.out.empty() ? a.artifact : a.out;
  std::ofstream file(path, std::ios::binary);
  file.write(r.body.data(), static_cast<std::streamsize>(r.body.size()));
  file.close();
  if (!file) throw std::runtime_error("-o: cannot write '" + path + "'");
  std::cerr << "easel: " << a.artifact << " (" << r.body.size() << " bytes) → " << path << "\n";
  return 0;
}

}  // namespace

void register_get(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<GetArgs>();
  CLI::App* cmd = app.add_subcommand("get", "Download an artifact of a job from a server");
  cmd->add_option("id", args->id, "Job id")->required();
  cmd->add_option("artifact", args->artifact, "Artifact name, e.g. canvas.png")->required();
  cmd->add_option("-o,--out", args->out, "File to write (default: the artifact's name; - stdout)");
  add_client_options(*cmd, args->client);
  cmd->callback([args, &exit_code] { exit_code = run_client_command([&] { return get(*args); }); });
}

}  // namespace easel::cli
