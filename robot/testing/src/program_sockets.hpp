#pragma once
// The outgoing TCP sockets of the fake controller's running program (URScript socket_open,
// socket_read_binary_integer, socket_close), by name, on the fake's io_context. Every method is
// called with the controller's mutex held, on its io thread; the sockets' completion handlers take
// the same mutex.

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace easel::robot::testing {

class ProgramSockets {
 public:
  enum class State { connecting, open, closed };  ///< closed: failed, or closed by either end
  enum class Connect { pending, succeeded, failed };
  enum class Read { ready, waiting, failed };

  ProgramSockets(boost::asio::io_context& io, std::mutex& mutex) : io_(io), mutex_(mutex) {}
  ~ProgramSockets();
  ProgramSockets(const ProgramSockets&) = delete;
  ProgramSockets& operator=(const ProgramSockets&) = delete;

  /// Starts connecting (an IPv4/IPv6 literal or "localhost"; any other host fails at once),
  /// replacing a socket of that name. Gives up after `timeout`.
  void open(const std::string& name, const std::string& host, std::uint16_t port,
            std::chrono::milliseconds timeout);
  /// How the connect of open() went: succeeded also when the socket has closed since (a peer that
  /// sent and closed at once); failed for a name not open (never, or closed here).
  [[nodiscard]] Connect connect_result(const std::string& name) const;
  /// `n` big-endian int32 into `out` once 4·n bytes arrived (ready). What the peer sent before it
  /// closed stays readable; a socket closed here (socket_close, a link outage) drops it (failed).
  Read read_ints(const std::string& name, std::size_t n, std::vector<std::int32_t>& out);
  void close(const std::string& name);
  void close_all();
  /// The most bytes any socket of the program held received but not yet read.
  [[nodiscard]] std::size_t max_unread_bytes() const;

 private:
  struct Link;
  boost::asio::io_context& io_;
  std::mutex& mutex_;
  std::map<std::string, std::shared_ptr<Link>> links_;
  std::size_t closed_max_unread_ = 0;  ///< of links closed and forgotten
};

}  // namespace easel::robot::testing
