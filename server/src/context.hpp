#pragma once
// What every connection shares: options, the router, the event hub, metrics, and the list of open
// connections that graceful shutdown walks.

#include <atomic>
#include <boost/asio/ip/address.hpp>
#include <boost/asio/thread_pool.hpp>
#include <map>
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

/// Connections open per client address, so that one client cannot take every connection
/// (HttpLimits::max_connections_per_client). A session holds its client's slot for its lifetime;
/// the WebSocket session an upgrade becomes takes the slot over.
class ClientConnections {
 public:
  class Slot {
   public:
    Slot(ClientConnections& owner, boost::asio::ip::address address, std::size_t rank)
        : owner_(owner), address_(std::move(address)), rank_(rank) {}
    Slot(const Slot&) = delete;
    Slot& operator=(const Slot&) = delete;
    ~Slot() { owner_.release(address_); }
    /// How many of this client's connections were open when this one was taken (1: the first).
    [[nodiscard]] std::size_t rank() const { return rank_; }

   private:
    ClientConnections& owner_;
    boost::asio::ip::address address_;
    std::size_t rank_;
  };

  [[nodiscard]] std::unique_ptr<Slot> take(const boost::asio::ip::address& address) {
    const std::lock_guard lock(mutex_);
    return std::make_unique<Slot>(*this, address, ++open_[address]);
  }

 private:
  void release(const boost::asio::ip::address& address) {
    const std::lock_guard lock(mutex_);
    const auto it = open_.find(address);
    if (it != open_.end() && --it->second == 0) open_.erase(it);
  }

  std::mutex mutex_;
  std::map<boost::asio::ip::address, std::size_t> open_;
};

using ClientSlot = std::unique_ptr<ClientConnections::Slot>;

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
  ClientConnections clients;
  std::atomic<bool> stopping{false};
};

}  // namespace easel::server
