#pragma once
// The Easel HTTP + WebSocket server: one port, a few I/O threads, a worker pool for jobs, a job
// store (SQLite in the data directory, or PostgreSQL: ServerOptions::store) and the job
// directories under ServerOptions::data_dir.
//
//   easel::server::Server server(options);   // opens the store, binds the port (throws on failure)
//   server.start();                          // serves in background threads
//   ...                                      // server.port() is the bound port
//   server.stop();                           // graceful: see stop()

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "easel/core/folder_lock.hpp"
#include "easel/server/options.hpp"

namespace easel::server {

/// Takes `data_dir` (created if absent) for this process: one server per data directory, so two
/// never run the same job or drive the same arm. Throws core::FolderBusy naming the holder ("easel
/// serve pid 4242 port 8080") when another process has it. Held until the lock is destroyed.
[[nodiscard]] core::FolderLock lock_data_dir(const std::filesystem::path& data_dir);

class Server {
 public:
  /// Takes the data directory (lock_data_dir), opens the job store and binds the listening socket.
  /// Throws core::FolderBusy when another server has the data directory, StoreError when the job
  /// store cannot be opened or another server uses it (a SQLite store), std::invalid_argument
  /// naming a bad option ("fleet.lease: …"), std::runtime_error (or
  /// boost::system::system_error for the socket) saying what else failed.
  explicit Server(ServerOptions options);
  /// The same with the data directory's lock already taken (by lock_data_dir, before anything
  /// that should not happen twice, such as connecting to an arm).
  Server(ServerOptions options, core::FolderLock data_dir_lock);
  ~Server();  ///< stop()s if still running
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// The port actually bound (useful with ServerOptions::port = 0).
  [[nodiscard]] std::uint16_t port() const;
  /// This server's name among the nodes of its store (ServerOptions::fleet.node, or the data
  /// directory's own).
  [[nodiscard]] const std::string& node() const;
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
