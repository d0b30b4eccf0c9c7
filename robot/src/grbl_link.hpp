#pragma once
// The byte stream to a GRBL controller: a TCP connection (a serial-to-network bridge, or a
// controller with a network port) or a serial device opened raw with termios. One file descriptor
// and poll(), so both kinds share one code path with a deadline on every operation. Unlike
// TimedSocket (whose read timeout closes the socket, right for request-reply links), a read that
// times out here returns nothing and keeps the link: the GRBL driver polls the stream.

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <string_view>

#include "timed_socket.hpp"  // LinkError, Millis

namespace easel::robot::detail {

class GrblLink {
 public:
  GrblLink() = default;
  ~GrblLink();
  GrblLink(const GrblLink&) = delete;
  GrblLink& operator=(const GrblLink&) = delete;

  void open_tcp(const std::string& host, std::uint16_t port, Millis timeout);
  /// Raw 8N1, no flow control, at `baud` (one of the standard rates 9600 … 230400).
  void open_serial(const std::string& device, int baud);
  /// Writes every byte or throws LinkError (timeout, connection_failed, not_connected).
  void write(std::string_view bytes, Millis timeout);
  /// What arrives within `timeout`: empty when nothing did (the link stays open). Throws LinkError
  /// when the peer closed the link or it failed.
  std::string read_some(Millis timeout);
  void close();
  [[nodiscard]] bool is_open() const { return fd_ >= 0; }
  /// Names the link in error messages ("GRBL at 127.0.0.1:23", "GRBL on /dev/ttyUSB0").
  [[nodiscard]] const std::string& peer() const { return peer_; }

 private:
  [[noreturn]] void fail(const std::string& what);
  void close_locked();
  /// Writes and close() may come from different threads (a pause while the job loop streams);
  /// reads come from one thread, which is also the only one that closes during a job.
  std::mutex mutex_;
  std::atomic<int> fd_{-1};
  bool serial_ = false;
  std::string peer_ = "GRBL";
};

/// termios speed constant for `baud`; throws std::invalid_argument naming the rate when the
/// rate is not one termios has.
[[nodiscard]] unsigned serial_speed(int baud);

}  // namespace easel::robot::detail
