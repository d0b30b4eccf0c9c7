#pragma once
// The Easel HTTP + WebSocket server: one port, a few I/O threads, a worker pool for jobs, a SQLite
// job store and the job directories under ServerOptions::data_dir.
//
//   easel::server::Server server(options);   // opens the store, binds the port (throws on failure)
//   server.start();                          // serves in background threads
//   ...                                      // server.port() is the bound port
//   server.stop();                           // graceful: see stop()

#include <cstdint>
#include <memory>

#include "easel/server/options.hpp"

namespace easel::server {

class Server {
 public:
  /// Creates the data directory, opens the job store and binds the listening socket. Throws
  /// std::runtime_error (or boost::system::system_error for the socket) saying what failed.
  explicit Server(ServerOptions options);
  ~Server();  ///< stop()s if still running
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// The port actually bound (useful with ServerOptions::port = 0).
  [[nodiscard]] std::uint16_t port() const;
  /// Recovers unfinished jobs and starts the I/O threads and the workers. Returns immediately.
  void start();
  /// Stops accepting connections, refuses new jobs with 503, lets running jobs reach their next
  /// stage boundary (they stay queued and resume on the next start), closes WebSockets with 1001
  /// and open HTTP connections after their current response, then joins every thread. Idempotent.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace easel::server
