// `easel serve`: the HTTP + WebSocket server. Works with no configuration: port 8080 on 127.0.0.1,
// data in ./easel-data. SIGINT/SIGTERM stop it gracefully (running jobs stop at a stage boundary
// and resume on the next start).

#include <pthread.h>

#include <cctype>
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <optional>

#include "commands.hpp"
#include "easel/pipeline/arm.hpp"
#include "easel/robot/make_camera.hpp"
#include "easel/server/job_store.hpp"
#include "easel/server/server.hpp"

namespace easel::cli {
namespace {

struct ServeArgs {
  server::ServerOptions options;
  std::size_t max_upload_mib = 128;
  long retry_after_s = 10;
  double read_timeout_s = 30.0;
  double body_timeout_s = 120.0;
  std::string arm = "model";
  std::string canvas_camera;  // robot::make_camera URI; empty: the arm's own canvas source
  // Plain flags (not `{false}` flags on the options) so that EASEL_NO_DASHBOARD=1 and
  // `no-dashboard = true` in a config file mean what they say.
  bool no_dashboard = false;
  bool no_resume = false;
  double lease_s = 15.0;
  double heartbeat_s = 3.0;
};

int serve(ServeArgs& a) {
  a.options.dashboard.enabled = !a.no_dashboard;
  a.options.resume_interrupted_jobs = !a.no_resume;
  a.options.http.upload_body_bytes = a.max_upload_mib << 20;
  a.options.jobs.retry_after = std::chrono::seconds(a.retry_after_s);
  if (a.read_timeout_s <= 0.0 || a.body_timeout_s <= 0.0) {
    std::cerr << "easel: --read-timeout and --body-timeout must be positive\n";
    return 2;
  }
  a.options.http.read_timeout =
      std::chrono::milliseconds(static_cast<long long>(a.read_timeout_s * 1000.0));
  a.options.http.body_timeout =
      std::chrono::milliseconds(static_cast<long long>(a.body_timeout_s * 1000.0));
  a.options.fleet.lease = std::chrono::milliseconds(static_cast<long long>(a.lease_s * 1000.0));
  a.options.fleet.heartbeat =
      std::chrono::milliseconds(static_cast<long long>(a.heartbeat_s * 1000.0));
  // Block the stop signals in every thread (the server's threads inherit the mask) and wait for
  // them here, so no handler runs in signal context.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  // The data directory first: a second server on it must stop here, before it connects to an arm.
  std::optional<core::FolderLock> data_dir_lock;
  try {
    data_dir_lock.emplace(server::lock_data_dir(a.options.data_dir));
  } catch (const std::exception& e) {
    std::cerr << "easel: cannot serve: " << e.what() << "\n";
    return 2;
  }
  std::string store_display;
  try {
    // Checked before an arm is connected; the store itself is opened by the server.
    store_display = server::parse_store_uri(a.options.store, a.options.data_dir).display;
  } catch (const std::exception& e) {
    std::cerr << "easel: --store: " << e.what() << "\n";
    return 2;
  }
  try {
    a.options.arm = pipeline::make_arm(a.arm);
  } catch (const std::exception& e) {
    std::cerr << "easel: --arm: " << e.what() << "\n";
    return 2;
  }
  if (!a.canvas_camera.empty()) {
    if (!a.options.arm) {
      std::cerr << "easel: --canvas-camera needs an arm (--arm)\n";
      return 2;
    }
    try {
      // Opened now: an absent or busy camera is an error at start, naming the device.
      a.options.arm->set_canvas_camera(robot::make_camera(a.canvas_camera));
    } catch (const std::exception& e) {
      std::cerr << "easel: --canvas-camera: " << e.what() << "\n";
      return 2;
    }
  }
  if (a.options.arm && a.options.jobs.workers != 1) {
    std::cerr << "easel: --arm " << a.arm
              << ": one job at a time may use the arm, so 1 worker instead of "
              << a.options.jobs.workers << std::endl;
    a.options.jobs.workers = 1;
  }
  try {
    server::Server srv(a.options, std::move(*data_dir_lock));
    srv.start();
    std::cerr << "easel: serving on http://" << a.options.bind_address << ":" << srv.port()
              << "/ (data in " << a.options.data_dir.string()
              << (a.options.store.empty() ? std::string() : ", jobs in " + store_display)
              << ") as node " << srv.node() << std::endl;
    int sig = 0;
    sigwait(&signals, &sig);
    std::cerr << "easel: " << (sig == SIGTERM ? "SIGTERM" : "SIGINT")
              << ": stopping (running jobs stop at the next stage boundary)" << std::endl;
    srv.stop();
    std::cerr << "easel: stopped" << std::endl;
    return 0;
  } catch (const server::StoreError& e) {
    std::cerr << "easel: --store: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    // The options the server checks itself: "fleet.lease: …" is --lease.
    std::string what = e.what();
    for (const auto& [field, flag] : {std::pair{"fleet.lease", "--lease"},
                                      {"fleet.heartbeat", "--heartbeat"},
                                      {"fleet.node", "--node"},
                                      {"fleet.address", "--advertise"}}) {
      if (what.starts_with(field)) what = flag + what.substr(std::string_view(field).size());
    }
    std::cerr << "easel: " << what << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "easel: cannot serve: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace

void register_serve(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<ServeArgs>();
  auto& o = args->options;
  CLI::App* cmd = app.add_subcommand("serve", "Run the HTTP + WebSocket API server");
  cmd->add_option("--port", o.port, "TCP port (0 picks a free one)")->capture_default_str();
  cmd->add_option("--bind", o.bind_address, "Address to listen on")->capture_default_str();
  cmd->add_option("--data-dir", o.data_dir, "Job directories (and the job store, unless --store)")
      ->capture_default_str();
  cmd->add_option("--store", o.store,
                  "Where the job list is kept: a SQLite file (PATH or sqlite:PATH; default "
                  "<data-dir>/easel.db) or a PostgreSQL database "
                  "(postgresql://user:password@host:port/dbname; docs/fleet.md)");
  cmd->add_option("--node", o.fleet.node,
                  "This server's name among those sharing the --store (default: a random name "
                  "kept in <data-dir>/node)");
  cmd->add_option("--advertise", o.fleet.address,
                  "host:port other servers and people reach this one at, as GET /v1/nodes lists "
                  "it (default: --bind and --port; this host's name when --bind is 0.0.0.0)");
  cmd->add_option("--jobs-dir", o.fleet.jobs_dir,
                  "Job directories (default <data-dir>/jobs); servers sharing a PostgreSQL "
                  "--store share it (docs/fleet.md)");
  cmd->add_option("--lease", args->lease_s,
                  "Seconds a job this server runs stays its without a heartbeat; then another "
                  "server sharing the --store takes it over")
      ->capture_default_str();
  cmd->add_option("--heartbeat", args->heartbeat_s,
                  "Seconds between this server's lease renewals (at most half of --lease)")
      ->capture_default_str();
  cmd->add_option("--token", o.token,
                  "Require 'Authorization: Bearer <token>' under /v1 (or set EASEL_TOKEN)");
  cmd->add_option("--allow-origin", o.allowed_origins,
                  "An origin (scheme://host:port) besides the server's own whose web pages may "
                  "submit, cancel and watch jobs; repeat for more (others get 403)");
  cmd->add_option("--workers", o.jobs.workers, "Jobs running at once")->capture_default_str();
  cmd->add_option("--queue", o.jobs.queue_capacity, "Jobs waiting before 429")
      ->capture_default_str();
  cmd->add_option("--retry-after", args->retry_after_s, "Retry-After seconds sent with 429")
      ->capture_default_str();
  cmd->add_option("--io-threads", o.io_threads, "I/O threads")->capture_default_str();
  cmd->add_option("--worker-nice", o.jobs.worker_nice,
                  "Added to the job workers' niceness, 0-19 (Linux, per thread): busy stages then "
                  "leave the cores to the I/O threads; 0 runs them at the server's priority")
      ->capture_default_str()
      ->check(CLI::Range(0, 19));
  cmd->add_option("--max-upload-mib", args->max_upload_mib, "Largest POST /v1/jobs body")
      ->capture_default_str();
  cmd->add_option("--read-timeout", args->read_timeout_s,
                  "Seconds to receive a request's header (and idle keep-alive)")
      ->capture_default_str();
  cmd->add_option("--body-timeout", args->body_timeout_s, "Seconds to receive a request body")
      ->capture_default_str();
  cmd->add_option("--max-connections", o.http.max_connections, "Open connections at most")
      ->capture_default_str();
  cmd->add_option("--max-connections-per-client", o.http.max_connections_per_client,
                  "Open connections of one client address at most (0: half of --max-connections)")
      ->capture_default_str();
  cmd->add_option("--max-job-pixels", o.jobs.inputs.max_job_pixels,
                  "Pixels of a job's images together (a pair, or four with the empty scene)")
      ->capture_default_str();
  cmd->add_option("--max-image-pixels", o.jobs.inputs.images.max_pixels,
                  "Pixels per uploaded image")
      ->capture_default_str();
  cmd->add_option("--arm", args->arm,
                  "What jobs paint with: " + pipeline::arm_spec_help() + " (an arm: 1 worker)")
      ->capture_default_str();
  cmd->add_option("--canvas-camera", args->canvas_camera,
                  "Camera that photographs the canvas for the feedback rounds (v4l2:/dev/video2, "
                  "dir:PATH, ...; docs/cameras.md); without one a real arm's job awaits a posted "
                  "photo (POST /v1/jobs/{id}/canvas)");
  cmd->add_option("--stereo-camera", o.captures.stereo_camera,
                  "Stereo head for POST /v1/captures (v4l2:/dev/video0+v4l2:/dev/video2, "
                  "sbs:v4l2:0, dir:L+dir:R)");
  cmd->add_option("--max-captures", o.captures.max_captures, "Captures kept (oldest go first)")
      ->capture_default_str();
  cmd->add_option("--web-dir", o.dashboard.dir,
                  "Dashboard folder served at / (default: clients/web found as a resource)");
  cmd->add_flag("--no-dashboard", args->no_dashboard, "Serve no dashboard at /");
  cmd->add_flag("--no-resume", args->no_resume,
                "Mark jobs interrupted by a stop as interrupted instead of resuming them");
  o.data_dir = "easel-data";
  cmd->allow_config_extras(CLI::config_extras_mode::error);
  // Every flag can also come from the environment (EASEL_ + its name: --data-dir is
  // EASEL_DATA_DIR) or from the [serve] section of the file given with `easel --config FILE`
  // (main.cpp; keys are the flag names: `data-dir = "/var/lib/easel"`, an unknown key is an
  // error). Precedence: command line, then the file, then the environment.
  for (CLI::Option* option : cmd->get_options()) {
    std::string name = option->get_single_name();
    if (name.empty() || name == "help") continue;
    std::string env = "EASEL_";
    for (const unsigned char c : name)
      env += c == '-' ? '_' : static_cast<char>(std::toupper(c));
    if (option->get_envname().empty()) option->envname(env);
  }
  cmd->callback([args, &exit_code] { exit_code = serve(*args); });
}

}  // namespace easel::cli
