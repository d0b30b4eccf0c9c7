// Server benchmarks on loopback (docs/server.md has the figures):
//   easel_server_bench http [--seconds 10] [--connections 32]
//     GET /v1/jobs/{id} with wrk while a CPU-bound job runs on the worker, against GET /healthz and
//     a trivial Beast responder (the peer) in the same run; once with the workers at the default
//     niceness, once at 0.
//   easel_server_bench ws [--clients 200] [--worker-nice 10]
//     200 WebSocket watchers of one job plus one client that never reads: every stage event must
//     reach every watcher; snapshot fan-out latency (event time → receipt) p50/p99; RSS per idle
//     watcher.
// It starts the server in-process with synthetic stages, so it needs no data and no pipeline
// stages.

#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "easel/pipeline/stage.hpp"
#include "easel/server/server.hpp"

namespace {
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

// Keeps one core busy for `seconds` with progress and snapshots, like a painting stage.
class BusyStage final : public easel::pipeline::Stage {
 public:
  BusyStage(std::string name, double seconds, int snapshots)
      : name_(std::move(name)), seconds_(seconds), snapshots_(snapshots) {}
  [[nodiscard]] std::string name() const override { return name_; }
  nlohmann::json configure(const nlohmann::json&) override { return nlohmann::json::object(); }
  void run(easel::pipeline::StageContext& ctx) override {
    cv::Mat canvas(480, 640, CV_8UC3, cv::Scalar(255, 255, 255));
    const auto t0 = Clock::now();
    const auto total = std::chrono::duration<double>(seconds_);
    int shown = 0;
    volatile double sink = 0;
    while (Clock::now() - t0 < total) {
      for (int i = 0; i < 20000; ++i)
        sink = sink + i * 0.5;
      const double f = std::chrono::duration<double>(Clock::now() - t0) / total;
      if (snapshots_ > 0 && f * snapshots_ >= shown + 1) {
        ++shown;
        cv::circle(canvas, {(shown * 37) % 640, (shown * 53) % 480}, 30,
                   cv::Scalar(shown % 255, 80, 200), cv::FILLED);
        ctx.progress(std::min(1.0, f));
        ctx.snapshot(canvas);
      }
    }
    ctx.write_json(name_ + ".json", {{"seconds", seconds_}});
  }

 private:
  std::string name_;
  double seconds_;
  int snapshots_;
};

std::string png(int w, int h) {
  cv::Mat m(h, w, CV_8UC3, cv::Scalar(90, 120, 200));
  std::vector<unsigned char> b;
  cv::imencode(".png", m, b);
  return {b.begin(), b.end()};
}

std::string http_call(std::uint16_t port, http::verb verb, const std::string& target,
                      const std::string& body = "", const std::string& type = "") {
  net::io_context ioc;
  beast::tcp_stream s(ioc);
  s.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  http::request<http::string_body> req(verb, target, 11);
  req.set(http::field::host, "127.0.0.1");
  if (!type.empty()) req.set(http::field::content_type, type);
  req.body() = body;
  req.prepare_payload();
  http::write(s, req);
  beast::flat_buffer buf;
  http::response<http::string_body> res;
  http::read(s, buf, res);
  return res.body();
}

std::string submit(std::uint16_t port) {
  const std::string l = png(64, 48), r = png(64, 48);
  std::string body = "--B\r\nContent-Disposition: form-data; name=\"left\"\r\n\r\n" + l +
                     "\r\n--B\r\nContent-Disposition: form-data; name=\"right\"\r\n\r\n" + r +
                     "\r\n--B--\r\n";
  return nlohmann::json::parse(
             http_call(port, http::verb::post, "/v1/jobs", body, "multipart/form-data; boundary=B"))
      .at("id");
}

long rss_kib() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return 0;
}

struct WrkResult {
  double rps = 0;
  std::string p50, p99;
  std::string raw;
};

WrkResult run_wrk(std::uint16_t port, const std::string& target, int seconds, int connections) {
  const std::string cmd = "wrk -t2 -c" + std::to_string(connections) + " -d" +
                          std::to_string(seconds) +
                          "s --latency http://127.0.0.1:" + std::to_string(port) + target + " 2>&1";
  WrkResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[512];
  while (fgets(buf, sizeof buf, p) != nullptr)
    r.raw += buf;
  pclose(p);
  std::istringstream in(r.raw);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string a, b;
    ls >> a >> b;
    if (a == "Requests/sec:") r.rps = std::stod(b);
    if (a == "50%") r.p50 = b;
    if (a == "99%") r.p99 = b;
  }
  return r;
}

// The peer: the smallest Beast HTTP server that answers every request with a fixed body (two I/O
// threads, a strand per connection, keep-alive), run in the same process while the same busy job
// runs. What it measures is what the machine allows, without routing, locks or JSON.
class TrivialResponder {
 public:
  explicit TrivialResponder(std::string body)
      : body_(std::move(body)), acceptor_(ioc_, {net::ip::make_address("127.0.0.1"), 0}) {
    accept();
    for (int i = 0; i < 2; ++i)
      threads_.emplace_back([this] { ioc_.run(); });
  }
  ~TrivialResponder() {
    ioc_.stop();
    for (auto& t : threads_)
      t.join();
  }
  TrivialResponder(const TrivialResponder&) = delete;
  TrivialResponder& operator=(const TrivialResponder&) = delete;
  [[nodiscard]] std::uint16_t port() const { return acceptor_.local_endpoint().port(); }

 private:
  struct Session : std::enable_shared_from_this<Session> {
    Session(tcp::socket s, const std::string& b) : stream(std::move(s)), body(b) {}
    void read() {
      req = {};
      http::async_read(stream, buf, req,
                       [self = shared_from_this()](beast::error_code ec, std::size_t) {
                         if (!ec) self->write();
                       });
    }
    void write() {
      res = {http::status::ok, req.version()};
      res.set(http::field::content_type, "application/json");
      res.body() = body;
      res.keep_alive(req.keep_alive());
      res.prepare_payload();
      http::async_write(stream, res,
                        [self = shared_from_this()](beast::error_code ec, std::size_t) {
                          if (!ec && self->res.keep_alive()) self->read();
                        });
    }
    beast::tcp_stream stream;
    beast::flat_buffer buf;
    http::request<http::string_body> req;
    http::response<http::string_body> res;
    const std::string& body;
  };
  void accept() {
    acceptor_.async_accept(net::make_strand(ioc_), [this](beast::error_code ec, tcp::socket s) {
      if (!ec) std::make_shared<Session>(std::move(s), body_)->read();
      accept();
    });
  }
  net::io_context ioc_{2};
  std::string body_;
  tcp::acceptor acceptor_;
  std::vector<std::thread> threads_;
};

// One server run with the workers at `worker_nice`: GET /v1/jobs/{id}, GET /healthz and the
// trivial peer (same body as the job) while the busy job runs.
bool bench_http_once(int seconds, int connections, int worker_nice) {
  easel::server::ServerOptions o;
  o.port = 0;
  o.data_dir = std::filesystem::temp_directory_path() / ("easel-bench-" + std::to_string(getpid()));
  o.jobs.worker_nice = worker_nice;
  o.stages = [seconds] {
    easel::pipeline::StageList l;
    l.push_back(std::make_unique<BusyStage>("busy", 6.0 * seconds + 10, 50));
    return l;
  };
  easel::server::Server server(o);
  server.start();
  const auto port = server.port();
  const std::string id = submit(port);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::string job_body = http_call(port, http::verb::get, "/v1/jobs/" + id);
  const auto job = run_wrk(port, "/v1/jobs/" + id, seconds, connections);
  const auto health = run_wrk(port, "/healthz", seconds, connections);
  WrkResult peer;
  {
    TrivialResponder responder(job_body);
    peer = run_wrk(responder.port(), "/", seconds, connections);
  }
  const auto state = nlohmann::json::parse(http_call(port, http::verb::get, "/v1/jobs/" + id));
  std::cout << "worker nice " << worker_nice << " (job " << state.at("state").get<std::string>()
            << " throughout):\n";
  std::cout << "  GET /v1/jobs/{id}:          " << job.rps << " req/s, p50 " << job.p50 << ", p99 "
            << job.p99 << "\n";
  std::cout << "  GET /healthz:               " << health.rps << " req/s, p50 " << health.p50
            << ", p99 " << health.p99 << "\n";
  std::cout << "  trivial Beast peer (" << job_body.size() << " B): " << peer.rps << " req/s, p50 "
            << peer.p50 << ", p99 " << peer.p99 << "\n";
  if (peer.rps > 0) std::cout << "  ratio job/peer req/s: " << job.rps / peer.rps << "\n";
  (void)http_call(port, http::verb::post, "/v1/jobs/" + id + ":cancel");
  server.stop();
  std::filesystem::remove_all(o.data_dir);
  return job.rps > 0;
}

// Workers at the server's default niceness and at 0 (the I/O threads compete with the CPU-bound
// stage on equal terms), each with the peer in the same run.
int bench_http(int seconds, int connections) {
  const bool a = bench_http_once(seconds, connections, easel::server::JobLimits{}.worker_nice);
  const bool b = bench_http_once(seconds, connections, 0);
  return a && b ? 0 : 1;
}

double wall_ms_now() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) * 1000.0 + static_cast<double>(ts.tv_nsec) / 1e6;
}

// "2026-12-13T19:00:00.123Z" → ms since the epoch (UTC).
double parse_time_ms(const std::string& t) {
  std::tm tm{};
  strptime(t.substr(0, 19).c_str(), "%Y-%m-%dT%H:%M:%S", &tm);
  const double ms = t.size() >= 23 ? std::stod(t.substr(20, 3)) : 0.0;
  return static_cast<double>(timegm(&tm)) * 1000.0 + ms;
}

struct Watcher : std::enable_shared_from_this<Watcher> {
  explicit Watcher(net::io_context& ioc) : ws(net::make_strand(ioc)) {}
  websocket::stream<beast::tcp_stream> ws;
  beast::flat_buffer buf;
  int stage_events = 0;
  bool done = false;
  std::vector<double> snapshot_latency_ms;
  double pending_snapshot_time = 0;
  void read() {
    ws.async_read(buf, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return;
      const double now = wall_ms_now();
      if (self->ws.got_binary()) {
        self->snapshot_latency_ms.push_back(now - self->pending_snapshot_time);
      } else {
        const auto e = nlohmann::json::parse(beast::buffers_to_string(self->buf.data()));
        const std::string type = e.at("type");
        if (type == "stage") ++self->stage_events;
        if (type == "snapshot") self->pending_snapshot_time = parse_time_ms(e.at("time"));
        if (type == "job" && e.at("state") == "succeeded") self->done = true;
      }
      self->buf.consume(self->buf.size());
      if (!self->done) self->read();
    });
  }
};

int bench_ws(int clients, int worker_nice) {
  easel::server::ServerOptions o;
  o.jobs.worker_nice = worker_nice;
  o.port = 0;
  o.data_dir =
      std::filesystem::temp_directory_path() / ("easel-bench-ws-" + std::to_string(getpid()));
  o.jobs.snapshot_interval = std::chrono::milliseconds(50);
  o.websocket.write_timeout = std::chrono::seconds(2);
  o.stages = [] {
    easel::pipeline::StageList l;
    l.push_back(std::make_unique<BusyStage>("sketch", 1.5, 20));
    l.push_back(std::make_unique<BusyStage>("paint", 3.0, 40));
    return l;
  };
  easel::server::Server server(o);
  server.start();
  const auto port = server.port();

  net::io_context ioc;
  const tcp::endpoint ep(net::ip::make_address("127.0.0.1"), port);
  // Idle memory: RSS growth per connected (handshaken, idle) watcher — client and server side both,
  // so an upper bound for the server's share.
  const long rss0 = rss_kib();
  std::vector<std::shared_ptr<Watcher>> watchers;
  for (int i = 0; i < clients; ++i)
    watchers.push_back(std::make_shared<Watcher>(ioc));
  // Handshakes need the job id; use the all-jobs stream so they can connect before the job exists.
  for (auto& w : watchers) {
    beast::get_lowest_layer(w->ws).connect(ep);
    w->ws.handshake("127.0.0.1", "/v1/events");
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const long rss1 = rss_kib();

  // One client that never reads, with a tiny receive buffer: it must not delay the others.
  tcp::socket stalled(ioc);
  stalled.open(tcp::v4());
  stalled.set_option(net::socket_base::receive_buffer_size(4096));
  stalled.connect(ep);
  {
    websocket::stream<tcp::socket&> hs(stalled);
    hs.handshake("127.0.0.1", "/v1/events");
  }

  const auto t0 = Clock::now();
  const std::string job = submit(port);
  for (auto& w : watchers)
    w->read();
  std::thread io([&] { ioc.run_for(std::chrono::seconds(30)); });
  io.join();
  const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();

  int complete = 0;
  int min_stage = 1 << 30;
  std::vector<double> lat;
  for (auto& w : watchers) {
    complete += w->done ? 1 : 0;
    min_stage = std::min(min_stage, w->stage_events);
    lat.insert(lat.end(), w->snapshot_latency_ms.begin(), w->snapshot_latency_ms.end());
  }
  std::sort(lat.begin(), lat.end());
  auto pct = [&](double p) {
    return lat.empty() ? 0.0 : lat[static_cast<std::size_t>(p * (lat.size() - 1))];
  };
  const auto metrics = http_call(port, http::verb::get, "/metrics");
  std::cout << clients << " watchers + 1 stalled client, job " << job << " in " << elapsed
            << " s\n";
  std::cout << "watchers that saw the job succeed: " << complete << "/" << clients
            << "; fewest stage events seen by one watcher: " << min_stage << " (job has 6)\n";
  std::cout << "snapshot fan-out latency (event time -> receipt, ms resolution): p50 " << pct(0.5)
            << " ms, p99 " << pct(0.99) << " ms, max " << (lat.empty() ? 0.0 : lat.back())
            << " ms over " << lat.size() << " frames\n";
  std::cout << "RSS per idle watcher (client + server side): "
            << (rss1 - rss0) * 1024.0 / clients / 1024.0 << " KiB\n";
  std::istringstream ms(metrics);
  std::string line;
  while (std::getline(ms, line)) {
    if (line.rfind("easel_websocket", 0) == 0) std::cout << line << "\n";
  }
  server.stop();
  std::filesystem::remove_all(o.data_dir);
  return complete == clients ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  int seconds = 10, connections = 32, clients = 200;
  int worker_nice = easel::server::JobLimits{}.worker_nice;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const int v = std::stoi(argv[i + 1]);
    if (k == "--seconds")
      seconds = v;
    else if (k == "--connections")
      connections = v;
    else if (k == "--clients")
      clients = v;
    else if (k == "--worker-nice")
      worker_nice = v;
  }
  if (mode == "http") return bench_http(seconds, connections);
  if (mode == "ws") return bench_ws(clients, worker_nice);
  std::cerr << "usage: easel_server_bench http [--seconds N] [--connections N] | ws [--clients N] "
               "[--worker-nice N]\n";
  return 2;
}
