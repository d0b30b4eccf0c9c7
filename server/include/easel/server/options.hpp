#pragma once
// Everything the server can be told, with the defaults `easel serve` uses when told nothing.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "easel/pipeline/arm.hpp"
#include "easel/pipeline/image_header.hpp"
#include "easel/pipeline/job.hpp"
#include "easel/server/multipart.hpp"

namespace easel::server {

struct HttpLimits {
  std::size_t header_bytes = 16 * 1024;             ///< request line + headers; more → 431
  std::size_t upload_body_bytes = 128ULL << 20;     ///< POST /v1/jobs; more → 413
  std::size_t small_body_bytes = 64 * 1024;         ///< every other request; more → 413
  std::chrono::milliseconds read_timeout{30'000};   ///< idle keep-alive and header read
  std::chrono::milliseconds body_timeout{120'000};  ///< reading a request body
  std::chrono::milliseconds write_timeout{30'000};  ///< one HTTP response
  std::size_t max_connections = 1024;  ///< HTTP + WebSocket; beyond it new sockets are closed
  /// One client address's share of max_connections; 0 = half of it. A client over its share gets
  /// 503 with Retry-After to its next request (up to 16 such connections at once, then its new
  /// sockets are closed), so one client with idle sockets cannot lock everyone else out.
  std::size_t max_connections_per_client = 0;
  /// Threads that handle the long requests (uploads, calibrations, captures, canvas photos) so
  /// that the I/O threads never wait on them: health checks, reads and event streams stay prompt
  /// while a stereo calibration runs for seconds.
  int blocking_threads = 2;
  /// Long requests waiting or running in that pool at once; one more is answered 503 with
  /// Retry-After instead of queueing without bound.
  std::size_t max_blocking_requests = 32;
};

struct WebSocketLimits {
  std::size_t max_message_bytes = 64 * 1024;  ///< client → server messages
  std::size_t max_queued_bytes = 8ULL << 20;  ///< pending stage/progress/log frames per client
  std::chrono::milliseconds write_timeout{10'000};  ///< one frame; a stalled client is closed
  std::chrono::milliseconds idle_timeout{30'000};   ///< pings at half of it; silence → closed
};

struct JobLimits {
  int workers = 1;  ///< jobs running at once (each is CPU-heavy; the host has few cores)
  /// Added to the worker threads' niceness (Linux, per thread; 0 leaves it): a CPU-bound stage
  /// then yields the cores to the I/O threads, so answers and event fan-out are not queued behind
  /// it (docs/server.md, "Latency").
  int worker_nice = 10;
  std::size_t queue_capacity = 16;       ///< queued (not running) jobs; more → 429
  std::chrono::seconds retry_after{10};  ///< advertised with 429
  std::size_t replay_events = 20'000;    ///< events kept in memory for ?since= resumption
  /// ... and at most about this many bytes of them (event text plus bookkeeping): events differ
  /// in size (a log line, a stage's artifact list), and a long-lived server's memory must not
  /// depend on which ones were recent.
  std::size_t replay_bytes = 4ULL << 20;
  /// Finished jobs stay in memory this long (the most recently finished ones); older ones are
  /// read from the job store when asked for, so memory does not grow with the job history.
  std::size_t finished_jobs_in_memory = 256;
  /// Sequence numbers are reserved in the store this many at a time (one SQLite write per block);
  /// a crash skips at most this many and never repeats one.
  std::uint64_t seq_reservation_block = 1024;
  std::chrono::milliseconds snapshot_interval{
      100};  ///< at most one PNG snapshot per job per interval
  /// Passed to run_job; `inputs.images` is also checked on the upload, before anything is decoded.
  pipeline::InputLimits inputs;
  MultipartLimits multipart;
  std::size_t max_params_bytes = 256 * 1024;
  std::size_t max_calibration_bytes = 256 * 1024;
};

/// The dashboard (clients/web) served at `/`, `/ui/...` and `/vendor/...` (docs/dashboard.md).
struct DashboardOptions {
  bool enabled = true;
  /// Empty: pipeline::find_resource("clients/web") when the server starts.
  std::filesystem::path dir;
  /// A larger file is refused (the page and its modules need well under 2 MiB each).
  std::uintmax_t max_file_bytes = 16ULL << 20;
};

/// Stereo captures (POST /v1/captures, docs/cameras.md).
struct CaptureOptions {
  /// A robot::make_stereo_camera URI ("v4l2:/dev/video0+v4l2:/dev/video2", "sbs:v4l2:0",
  /// "dir:left+dir:right"); empty: POST /v1/captures answers 409.
  std::string stereo_camera;
  std::size_t max_captures = 20;  ///< kept under <data_dir>/captures; the oldest go first
};

/// One server among several sharing a job store (docs/fleet.md). Every server is a node, the one
/// of a SQLite store too: it claims the jobs it runs from the store and holds each with a lease.
struct FleetOptions {
  /// This server's name among the nodes; unique among those alive. Empty: the data directory's
  /// own (a random "node-…" made on first start and kept in <data_dir>/node).
  std::string node;
  /// Where the job directories are (uploads, artifacts, manifests); empty: <data_dir>/jobs. Nodes
  /// that share a PostgreSQL store share this folder (a network file system or a shared volume),
  /// since a job may finish on another node than the one it was submitted to.
  std::filesystem::path jobs_dir;
  /// How long a claimed job stays this node's without a heartbeat. After it, another node takes
  /// the job over and resumes it from its finished stages.
  std::chrono::milliseconds lease{15'000};
  /// How often the node renews its leases and reads what other nodes asked of its jobs (a
  /// cancel, a pause); a third of the lease or less.
  std::chrono::milliseconds heartbeat{3'000};
  /// How often an idle worker looks in the store for a job (a submission to this node wakes it
  /// at once; one to another node is seen within this).
  std::chrono::milliseconds poll{500};
  /// With a PostgreSQL store every snapshot (a PNG of the canvas) goes through the store to every
  /// node: at most one per job per this interval, if longer than JobLimits::snapshot_interval.
  /// At 10 a second they cost a node ~20 % of its jobs per minute (bench/fleet-throughput).
  std::chrono::milliseconds snapshot_interval{1000};
  /// Where the node's API answers for people and other nodes, as registered (host:port). Empty:
  /// the bind address and port, or this host's name and the port when it listens on every
  /// interface (0.0.0.0, ::: a container's name on its network).
  std::string address;
  /// The data directory's identity (the contents of <data_dir>/node); the server fills it in. A
  /// node registering with the name and home it had is itself after a restart.
  std::string home;
};

/// Builds the stages of a new job. The default is pipeline::default_stages(); tests substitute
/// their own.
using StageFactory = std::function<pipeline::StageList()>;

struct ServerOptions {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 8080;                      ///< 0 picks a free port (see Server::port())
  std::filesystem::path data_dir = "easel-data";  ///< easel.db and jobs/<id>/
  /// Where the job list is kept (parse_store_uri): empty for `data_dir`/easel.db, "sqlite:PATH",
  /// or "postgresql://user:password@host:port/dbname" for a PostgreSQL database (docs/fleet.md).
  /// The job directories are `fleet.jobs_dir` either way.
  std::string store;
  std::string token;  ///< when not empty, /v1 requires "Authorization: Bearer <token>"
  /// Origins (scheme://host[:port]) besides the server's own whose pages may change state (POST,
  /// PUT, DELETE, PATCH under /v1) and attach to event streams. Any other Origin, or a
  /// Sec-Fetch-Site of cross-site or same-site, is refused with 403: a web page the user visits
  /// must not submit or cancel jobs on a server that may drive an arm. Requests without either
  /// header (curl, the CLI, scripts) are not browsers' and pass.
  std::vector<std::string> allowed_origins;
  int io_threads = 2;
  HttpLimits http;
  WebSocketLimits websocket;
  JobLimits jobs;
  DashboardOptions dashboard;
  StageFactory stages = pipeline::default_stages;
  /// On start, a job this node was running when it stopped is queued again and resumes from its
  /// last finished stage (true), or is marked interrupted with the reason (false). Jobs waiting in
  /// the queue stay queued either way.
  bool resume_interrupted_jobs = true;
  /// What jobs paint with (pipeline::make_arm); null = the 2D paint model. One job at a time may
  /// use an arm, so with one the server runs a single worker whatever `jobs.workers` says.
  std::shared_ptr<pipeline::Arm> arm;
  CaptureOptions captures;
  FleetOptions fleet;
};

}  // namespace easel::server
