#pragma once
// The link the resident control program opens back to the driver (socket_open in
// easel_control.script) and reads its motion messages from. The driver listens; every call here
// returns at once (the job loop polls it between RTDE samples), and what the socket cannot take
// yet waits in a bounded queue, so a controller that stops reading never blocks the loop that
// feeds the watchdog.

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "timed_socket.hpp"

namespace easel::robot::detail {

class MotionLink {
 public:
  MotionLink();
  ~MotionLink();
  MotionLink(const MotionLink&) = delete;
  MotionLink& operator=(const MotionLink&) = delete;

  /// Listens on `address` (the driver's end of its controller links), `port` (0: a free one);
  /// throws LinkError when it cannot.
  void listen(const std::string& address, std::uint16_t port);
  [[nodiscard]] bool listening() const;
  [[nodiscard]] std::uint16_t port() const;
  /// Takes a waiting connection from `controller` (an address), in place of the current one, whose
  /// queue is dropped. Connections from anywhere else are closed: the plan goes to the arm only.
  bool poll_accept(const std::string& controller);
  [[nodiscard]] bool connected() const;
  /// Queues bytes and writes what the socket takes now. Throws LinkError when the peer has gone.
  void send(std::span<const std::uint8_t> bytes);
  /// Writes queued bytes the socket takes now; false when none were waiting.
  bool flush();
  [[nodiscard]] std::size_t queued_bytes() const;
  void close_peer();
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace easel::robot::detail
