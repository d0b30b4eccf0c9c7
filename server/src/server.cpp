#include "easel/server/server.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/address.hpp>
#include <condition_variable>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>

#include "context.hpp"
#include "easel/pipeline/job_directory.hpp"
#include "easel/server/job_store.hpp"
#include "event_feed.hpp"
#include "job_manager.hpp"
#include "listener.hpp"

namespace easel::server {
namespace net = boost::asio;

namespace {

// The data directory's identity, kept in <data_dir>/node: a random name made on first start, so a
// restarted server is the same node of its store and takes its jobs back at once.
std::string data_dir_identity(const std::filesystem::path& data_dir) {
  const auto file = data_dir / "node";
  if (std::filesystem::exists(file)) {
    std::string id = pipeline::read_file(file);
    while (!id.empty() && (id.back() == '\n' || id.back() == '\r' || id.back() == ' '))
      id.pop_back();
    if (!id.empty()) return id;
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::random_device random;
  std::string id = "node-";
  for (int i = 0; i < 8; ++i)
    id.push_back(kHex[random() & 0xFU]);
  pipeline::write_file_atomic(file, id + "\n");
  return id;
}

// What a node registers as its address when not told (FleetOptions::address): an address it
// listens on that others can use.
std::string advertised_address(const std::string& bind, std::uint16_t port) {
  std::string host = bind;
  if (bind == "0.0.0.0" || bind == "::") {
    std::array<char, 256> name{};
    host = ::gethostname(name.data(), name.size() - 1) == 0 && name[0] != '\0' ? name.data() : bind;
  }
  if (host.find(':') != std::string::npos) host = "[" + host + "]";
  return host + ":" + std::to_string(port);
}

// The fleet options checked and completed: the node's name and home, the job directories' root.
ServerOptions resolved(ServerOptions o) {
  auto& fleet = o.fleet;
  if (fleet.lease <= std::chrono::milliseconds(0))
    throw std::invalid_argument("fleet.lease: must be positive");
  if (fleet.heartbeat <= std::chrono::milliseconds(0) || fleet.heartbeat * 2 > fleet.lease)
    throw std::invalid_argument("fleet.heartbeat: must be positive and at most half of the lease");
  if (fleet.poll <= std::chrono::milliseconds(0))
    throw std::invalid_argument("fleet.poll: must be positive");
  if (parse_store_uri(o.store, o.data_dir).kind == StoreLocation::Kind::postgresql)
    o.jobs.snapshot_interval = std::max(o.jobs.snapshot_interval, fleet.snapshot_interval);
  const bool printable =
      std::all_of(fleet.node.begin(), fleet.node.end(), [](char c) { return c > ' ' && c < 0x7f; });
  const bool address_printable = std::all_of(fleet.address.begin(), fleet.address.end(),
                                             [](char c) { return c > ' ' && c < 0x7f; });
  if (fleet.address.size() > 255 || !address_printable) {
    throw std::invalid_argument(
        "fleet.address: at most 255 printable characters without spaces (host:port)");
  }
  if (fleet.node.size() > 64 || !printable) {
    throw std::invalid_argument(
        "fleet.node: at most 64 printable characters without spaces, got '" + fleet.node + "'");
  }
  fleet.home = data_dir_identity(o.data_dir);
  if (fleet.node.empty()) fleet.node = fleet.home;
  if (fleet.jobs_dir.empty()) fleet.jobs_dir = o.data_dir / "jobs";
  std::filesystem::create_directories(fleet.jobs_dir);
  return o;
}

std::string holder_text(std::optional<std::uint16_t> port) {
  std::string text = "easel serve pid " + std::to_string(::getpid());
  if (port) text += " port " + std::to_string(*port);
  return text;
}
}  // namespace

core::FolderLock lock_data_dir(const std::filesystem::path& data_dir) {
  std::filesystem::create_directories(data_dir);
  return core::FolderLock::acquire(data_dir / "easel.lock", holder_text(std::nullopt));
}

struct Server::Impl {
  Impl(ServerOptions o, core::FolderLock l)
      : options(resolved(std::move(o))),
        lock(std::move(l)),
        store(open_job_store(parse_store_uri(options.store, options.data_dir))),
        log(open_event_log(parse_store_uri(options.store, options.data_dir), options.fleet.node)),
        // Above both the persisted reservation and any job's last_seq (a store written before
        // reservations existed has only the latter); a fleet's log numbers its own.
        start_events(hub_start(log.get(), std::max(store->max_seq(), store->reserved_seq()),
                               options.jobs.replay_events)),
        hub(start_events.last_seq, options.jobs.replay_events,
            {[this](std::uint64_t up_to) { store->reserve_seq(up_to); },
             options.jobs.seq_reservation_block},
            options.jobs.replay_bytes, log.get()),
        jobs(options, *store, hub, metrics),
        captures(options, hub),
        router(options, jobs, metrics, &captures),
        ctx(options, router, hub, metrics, connections, blocking),
        ioc(std::max(1, options.io_threads)),
        listener(std::make_shared<Listener>(
            ioc, net::ip::tcp::endpoint(net::ip::make_address(options.bind_address), options.port),
            ctx)) {
    for (const auto& e : start_events.replay)
      hub.deliver(e);
    start_events.replay = {};
    lock.describe(holder_text(listener->port()));
    // A SQLite store serves one server; a PostgreSQL one a fleet, whose nodes claim jobs.
    store->lock_for_serving(holder_text(listener->port()));
    if (options.fleet.address.empty())
      options.fleet.address = advertised_address(options.bind_address, listener->port());
  }

  ServerOptions options;
  core::FolderLock lock;  // taken before the store is opened, released after everything else
  Metrics metrics;
  std::unique_ptr<JobStore> store;
  std::unique_ptr<EventLog> log;  // a fleet's (PostgreSQL): every node's events, one order
  HubStart start_events;
  EventHub hub;
  std::optional<EventFeed> feed;  // while started, with a log
  JobManager jobs;
  Captures captures;
  Router router;
  ConnectionRegistry connections;
  ServerContext ctx;  // refers to `blocking`, constructed below, but does not use it before start()
  net::io_context ioc;
  // Its threads are joined in stop(); tasks it never ran are destroyed with it. Those hold sessions
  // (sockets of ioc, a tracked executor of ioc, ctx), so it is declared after ioc and ctx and
  // destroyed before them.
  net::thread_pool blocking{static_cast<std::size_t>(std::max(1, options.http.blocking_threads))};
  std::shared_ptr<Listener> listener;
  std::optional<net::executor_work_guard<net::io_context::executor_type>> guard;
  std::vector<std::thread> threads;
  std::mutex mutex;
  std::condition_variable done;
  int running_threads = 0;
  bool started = false;
  bool stopped = false;
};

Server::Server(ServerOptions options) : Server(options, lock_data_dir(options.data_dir)) {}

Server::Server(ServerOptions options, core::FolderLock data_dir_lock)
    : impl_(std::make_unique<Impl>(std::move(options), std::move(data_dir_lock))) {}

Server::~Server() {
  stop();
}

std::uint16_t Server::port() const {
  return impl_->listener->port();
}

const std::string& Server::node() const {
  return impl_->options.fleet.node;
}

void Server::start() {
  auto& d = *impl_;
  if (d.started) return;
  d.started = true;
  if (d.log) {
    const std::uint64_t after = d.hub.last_seq();
    d.feed.emplace(*d.log, d.hub, after);
  }
  d.jobs.start();
  d.guard.emplace(d.ioc.get_executor());
  d.listener->run();
  const int n = std::max(1, d.options.io_threads);
  d.running_threads = n;
  for (int i = 0; i < n; ++i) {
    d.threads.emplace_back([&d] {
      d.ioc.run();
      const std::lock_guard lock(d.mutex);
      --d.running_threads;
      d.done.notify_all();
    });
  }
}

void Server::stop() {
  auto& d = *impl_;
  if (!d.started || d.stopped) return;
  d.stopped = true;
  d.ctx.stopping = true;
  d.listener->stop();
  d.jobs.stop();   // waits for the running stages to reach a boundary
  d.feed.reset();  // after the last events are delivered
  d.hub.close_all();
  d.connections.shut_all();
  d.guard.reset();
  {
    // Sessions finish their last write and close; a peer that does not cooperate is cut after 3 s.
    std::unique_lock lock(d.mutex);
    if (!d.done.wait_for(lock, std::chrono::seconds(3), [&d] { return d.running_threads == 0; })) {
      d.ioc.stop();
    }
  }
  for (auto& t : d.threads)
    t.join();
  d.threads.clear();
  // A long request still running finishes (its answer has nowhere to go); queued ones are dropped.
  d.blocking.stop();
  d.blocking.join();
}

}  // namespace easel::server
