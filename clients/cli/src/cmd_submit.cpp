// `easel submit`: sends a job to a server (uploaded images or a bundled sample) and prints its
// id; with --watch, follows it like `easel watch`.

#include <iostream>

#include "api_client.hpp"
#include "commands.hpp"

namespace easel::cli {
namespace {

struct SubmitArgs {
  ClientArgs client;
  std::string left, right, background_left, background_right, calibration, params, sample;
  std::string idempotency_key;
  std::string arm, node;  // where a fleet is to paint it (empty: any server that can)
  bool watch = false;
};

std::string image_type(const std::string& path) {
  const auto dot = path.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  return ext == ".jpg" || ext == ".jpeg" || ext == ".JPG" ? "image/jpeg" : "image/png";
}

std::string base_name(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

int submit(const SubmitArgs& a) {
  if (a.sample.empty() && (a.left.empty() || a.right.empty())) {
    throw std::invalid_argument("give LEFT and RIGHT images, or --sample NAME");
  }
  if (!a.sample.empty() && !a.left.empty()) {
    throw std::invalid_argument("--sample: give either a sample or images, not both");
  }
  std::vector<FormPart> parts;
  auto image = [&](const std::string& field, const std::string& path) {
    if (path.empty()) return;
    parts.push_back({field, read_input_file(path, field), base_name(path), image_type(path)});
  };
  image("left", a.left);
  image("right", a.right);
  image("background_left", a.background_left);
  image("background_right", a.background_right);
  if (!a.calibration.empty()) {
    parts.push_back({"calibration", read_input_file(a.calibration, "--calibration"),
                     base_name(a.calibration), "application/yaml"});
  }
  if (!a.sample.empty()) parts.push_back({"sample", a.sample, "", ""});
  if (!a.params.empty()) {
    parts.push_back({"params", read_input_file(a.params, "--params"), "", "application/json"});
  }
  // Checked by the server, which knows its fleet (a 422 naming the field).
  if (!a.arm.empty()) parts.push_back({"arm", a.arm, "", ""});
  if (!a.node.empty()) parts.push_back({"node", a.node, "", ""});
  std::map<std::string, std::string> headers;
  if (!a.idempotency_key.empty()) headers["Idempotency-Key"] = "\"" + a.idempotency_key + "\"";
  const ApiClient client = a.client.client();
  const auto job = client.post_form("/v1/jobs", parts, headers);
  const std::string id = job.at("id");
  std::cout << id << std::endl;
  if (!a.watch) return 0;
  return watch_job(client, id);
}

}  // namespace

void register_submit(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<SubmitArgs>();
  CLI::App* cmd = app.add_subcommand(
      "submit", "Submit a job to a server (images or a bundled sample); prints its id");
  cmd->add_option("left", args->left, "Left image of the stereo pair");
  cmd->add_option("right", args->right, "Right image of the stereo pair");
  cmd->add_option("--background-left", args->background_left, "Left image of the empty scene");
  cmd->add_option("--background-right", args->background_right, "Right image of the empty scene");
  cmd->add_option("--calibration", args->calibration, "Stereo calibration (OpenCV YAML)");
  cmd->add_option("--params", args->params, "Parameters: JSON file of stage sections");
  cmd->add_option("--sample", args->sample, "A bundled sample scene instead of images (e.g. vase)");
  cmd->add_option("--idempotency-key", args->idempotency_key,
                  "Retrying with the same key returns the same job");
  cmd->add_option("--arm", args->arm,
                  "Paint with this kind of arm: model, sim, ur or grbl (default: any server)");
  cmd->add_option("--node", args->node,
                  "Run on the server of this name (`easel serve --node`; default: any)");
  cmd->add_flag("--watch", args->watch, "Follow the job and exit with its outcome (as `watch`)");
  add_client_options(*cmd, args->client);
  cmd->callback(
      [args, &exit_code] { exit_code = run_client_command([&] { return submit(*args); }); });
}

}  // namespace easel::cli
