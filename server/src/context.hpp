#pragma once
// What every connection shares: options, the router, the event hub, metrics, and the list of open
// connections that graceful shutdown walks.

#include <atomic>
#include <boost/asio/thread_pool.hpp>
#include <memory>
#include <mutex>
#include <vector>

#include "easel/server/options.hpp"
#include "event_hub.hpp"
#include "metrics.hpp"
#include "router.hpp"

namespace easel::server {

/// A connection the server can ask to close (from any thread; it posts onto its own strand).
class Closable {
 public:
  virtual ~Closable() = default;
  virtual void shut() = 0;
};

class ConnectionRegistry {
 public:
  void add(const std::shared_ptr<Closable>& c) {
    const std::lock_guard lock(mutex_);
    if (++adds_ % 256 == 0) {
      std::erase_if(items_, [](const std::weak_ptr<Closable>& w) { return w.expired(); });
    }
    items_.push_back(c);
  }
  void shut_all() {
    std::vector<std::shared_ptr<Closable>> live;
    {
      const std::lock_guard lock(mutex_);
      for (auto& w : items_) {
        if (auto p = w.lock()) live.push_back(std::move(p));
      }
      items_.clear();
    }
    for (auto& c : live)
      c->shut();
  }

 private:
  std::mutex mutex_;
  std::vector<std::weak_ptr<Closable>> items_;
  std::size_t adds_ = 0;
};

struct ServerContext {
  ServerContext(const ServerOptions& o, const Router& r, EventHub& h, Metrics& m,
                ConnectionRegistry& c, boost::asio::thread_pool& b)
      : options(o), router(r), hub(h), metrics(m), connections(c), blocking(b) {}
  const ServerOptions& options;
  const Router& router;
  EventHub& hub;
  Metrics& metrics;
  ConnectionRegistry& connections;
  /// Where the long requests are handled (HttpLimits::blocking_threads, runs_long()).
  boost::asio::thread_pool& blocking;  ///< in-flight count: Metrics::blocking_requests
  std::atomic<std::size_t> open_connections{0};
  std::atomic<bool> stopping{false};
};

}  // namespace easel::server
