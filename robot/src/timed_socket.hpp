#pragma once
// A TCP connection whose every operation has a deadline. Each socket owns its io_context and runs
// one asynchronous operation at a time with run_for(), so a peer that never answers costs at most
// the timeout.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "easel/robot/arm_driver.hpp"

namespace easel::robot::detail {

/// A failed or timed-out network operation; `code` is timeout, connection_failed or protocol_error.
class LinkError : public std::runtime_error {
 public:
  LinkError(ErrorCode code, const std::string& what) : std::runtime_error(what), code_(code) {}
  [[nodiscard]] ErrorCode code() const { return code_; }

 private:
  ErrorCode code_;
};

using Millis = std::chrono::milliseconds;

class TimedSocket {
 public:
  /// `peer` names the connection in error messages ("RTDE", "dashboard", ...).
  explicit TimedSocket(std::string peer);
  ~TimedSocket();
  TimedSocket(const TimedSocket&) = delete;
  TimedSocket& operator=(const TimedSocket&) = delete;

  void connect(const std::string& host, std::uint16_t port, Millis timeout);
  void write(std::span<const std::uint8_t> bytes, Millis timeout);
  void write(const std::string& text, Millis timeout);
  /// Appends at least one byte to `out`.
  void read_some(std::vector<std::uint8_t>& out, Millis timeout);
  /// One line without its terminator; longer lines than max_length are a protocol error.
  std::string read_line(Millis timeout, std::size_t max_length = 1024);
  /// Half-close: the peer sees end-of-stream while this side can still read.
  void shutdown_send();
  void close();
  [[nodiscard]] bool is_open() const;
  /// Bytes received and not yet read (0 when not connected).
  [[nodiscard]] std::size_t available() const;
  /// This end's address, as the peer sees it (empty when not connected).
  [[nodiscard]] std::string local_address() const;
  /// The peer's address (empty when not connected).
  [[nodiscard]] std::string remote_address() const;

 private:
  struct Impl;  // keeps Asio out of every file that only uses the socket
  std::unique_ptr<Impl> impl_;
};

}  // namespace easel::robot::detail
