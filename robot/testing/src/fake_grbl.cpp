// The fake GRBL's TCP side: one client at a time on 127.0.0.1, a 1 ms tick that feeds the machine
// the bytes received and sends what it wrote; link faults.

#include "easel/robot/testing/fake_grbl.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "fake_grbl_machine.hpp"

namespace easel::robot::testing {

using detail::Clock;

struct FakeGrbl::Impl {
  explicit Impl(const FakeGrblOptions& o) : options(o), machine(o) {}
  void listen();
  void open_pty();
  void run();
  void tick();
  void accept_client(Clock::time_point now);
  void read_client(Clock::time_point now);
  void close_client();
  void send_output();

  FakeGrblOptions options;
  detail::GrblMachine machine;
  mutable std::mutex mutex;
  std::thread thread;
  std::atomic<bool> stop{false};
  int listen_fd = -1;
  int client_fd = -1;
  int pty_slave_fd = -1;  ///< kept open so that the pty stays raw between the driver's opens
  std::string device;
  std::uint16_t port = 0;
  int connections = 0;
  std::string unsent;
  bool silent = false;
  long drop_at_line = -1;  ///< machine.lines_received() at which the link drops
  std::chrono::milliseconds refuse_for{0};
  Clock::time_point refuse_until{};
  Clock::time_point last_tick{};
};

void FakeGrbl::Impl::open_pty() {
  client_fd = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (client_fd < 0 || ::grantpt(client_fd) != 0 || ::unlockpt(client_fd) != 0) {
    throw std::runtime_error(std::string("FakeGrbl: no pseudo-terminal: ") + std::strerror(errno));
  }
  device = ::ptsname(client_fd);
  pty_slave_fd = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
  termios tty{};
  if (pty_slave_fd < 0 || ::tcgetattr(pty_slave_fd, &tty) != 0) {
    throw std::runtime_error("FakeGrbl: cannot open " + device + ": " + std::strerror(errno));
  }
  ::cfmakeraw(&tty);
  ::tcsetattr(pty_slave_fd, TCSANOW, &tty);
  connections = 1;
}

void FakeGrbl::Impl::listen() {
  if (options.serial_pty) {
    open_pty();
    return;
  }
  listen_fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  const int one = 1;
  ::setsockopt(listen_fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(options.port);
  if (::bind(listen_fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::listen(listen_fd, 4) != 0) {
    const std::string why = std::strerror(errno);
    ::close(listen_fd);
    throw std::runtime_error(
        "FakeGrbl: cannot listen on 127.0.0.1:" + std::to_string(options.port) + ": " + why);
  }
  socklen_t length = sizeof addr;
  ::getsockname(listen_fd, reinterpret_cast<sockaddr*>(&addr), &length);
  port = ntohs(addr.sin_port);
}

void FakeGrbl::Impl::close_client() {
  if (options.serial_pty) {
    return;  // a serial line stays
  }
  if (client_fd >= 0) {
    ::close(client_fd);
  }
  client_fd = -1;
  unsent.clear();
}

void FakeGrbl::Impl::accept_client(Clock::time_point now) {
  const int fd = ::accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
  if (fd < 0) {
    return;
  }
  if (now < refuse_until || client_fd >= 0) {
    ::close(fd);  // an outage, or the one serial port is taken
    return;
  }
  client_fd = fd;
  ++connections;
  machine.connected();
}

void FakeGrbl::Impl::read_client(Clock::time_point now) {
  char buffer[4096];
  const ssize_t n = options.serial_pty ? ::read(client_fd, buffer, sizeof buffer)
                                       : ::recv(client_fd, buffer, sizeof buffer, 0);
  if (options.serial_pty && n <= 0) {
    return;
  }
  if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
    close_client();
    return;
  }
  for (ssize_t i = 0; i < n; ++i) {
    machine.receive(buffer[i], now);
    if (drop_at_line >= 0 && machine.lines_received() >= drop_at_line) {
      drop_at_line = -1;
      close_client();
      refuse_until = now + refuse_for;
      machine.events.push_back({"drop", now});
      return;  // the rest of the chunk was lost with the link
    }
  }
}

void FakeGrbl::Impl::send_output() {
  unsent += machine.take_output();
  if (client_fd < 0) {
    unsent.clear();
    return;
  }
  while (!unsent.empty()) {
    const ssize_t n = options.serial_pty
                          ? ::write(client_fd, unsent.data(), unsent.size())
                          : ::send(client_fd, unsent.data(), unsent.size(), MSG_NOSIGNAL);
    if (n <= 0) {
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        return;
      }
      close_client();
      return;
    }
    unsent.erase(0, static_cast<std::size_t>(n));
  }
}

void FakeGrbl::Impl::tick() {
  pollfd fds[2] = {{listen_fd, POLLIN, 0}, {client_fd, POLLIN, 0}};
  ::poll(fds, 2, 1);  // a negative fd (no listener, no client) is skipped
  std::lock_guard lock(mutex);
  const auto now = Clock::now();
  // Reads first: a client that closed before the next one connected has gone (one at a time).
  if (client_fd >= 0 && (fds[1].revents & (POLLIN | POLLHUP | POLLERR)) != 0) {
    read_client(now);
  }
  if ((fds[0].revents & POLLIN) != 0) {
    accept_client(now);
  }
  const double dt = std::chrono::duration<double>(now - last_tick).count();
  last_tick = now;
  if (silent) {
    (void)machine.take_output();
    return;
  }
  machine.step(dt * options.time_scale, now);
  send_output();
}

void FakeGrbl::Impl::run() {
  last_tick = Clock::now();
  while (!stop) {
    tick();
  }
}

FakeGrbl::FakeGrbl(const FakeGrblOptions& options) : impl_(std::make_unique<Impl>(options)) {
  if (!(options.time_scale > 0.0)) {
    throw std::invalid_argument("FakeGrbl: time_scale must be > 0");
  }
  impl_->listen();
  impl_->thread = std::thread([this] { impl_->run(); });
}

FakeGrbl::~FakeGrbl() {
  impl_->stop = true;
  impl_->thread.join();
  impl_->options.serial_pty = false;  // now close the pty too
  impl_->close_client();
  if (impl_->listen_fd >= 0) {
    ::close(impl_->listen_fd);
  }
  if (impl_->pty_slave_fd >= 0) {
    ::close(impl_->pty_slave_fd);
  }
}

std::uint16_t FakeGrbl::port() const {
  return impl_->port;
}

std::string FakeGrbl::device() const {
  return impl_->device;
}

std::vector<std::string> FakeGrbl::violations() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->machine.violations;
}

std::size_t FakeGrbl::max_rx_fill() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->machine.max_rx;
}

std::vector<FakeGrblMove> FakeGrbl::moves() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->machine.moves;
}

std::vector<std::string> FakeGrbl::lines() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->machine.lines;
}

std::vector<FakeGrblEvent> FakeGrbl::events() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->machine.events;
}

std::string FakeGrbl::state() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->machine.state_text();
}

Eigen::Vector3d FakeGrbl::position_mm() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->machine.position();
}

int FakeGrbl::connections() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->connections;
}

double FakeGrbl::sim_time_s() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->machine.sim_time();
}

void FakeGrbl::raise_alarm(int code) {
  std::lock_guard lock(impl_->mutex);
  impl_->machine.raise_alarm(code, Clock::now());
}

void FakeGrbl::drop_link_after_lines(int n, std::chrono::milliseconds refuse_for) {
  std::lock_guard lock(impl_->mutex);
  impl_->drop_at_line = impl_->machine.lines_received() + n;
  impl_->refuse_for = refuse_for;
}

void FakeGrbl::set_time_scale(double time_scale) {
  if (!(time_scale > 0.0)) {
    throw std::invalid_argument("FakeGrbl: time_scale must be > 0");
  }
  std::lock_guard lock(impl_->mutex);
  impl_->options.time_scale = time_scale;
}

void FakeGrbl::set_silent(bool silent) {
  std::lock_guard lock(impl_->mutex);
  impl_->silent = silent;
}

void FakeGrbl::refuse_lines_containing(const std::string& text, int code) {
  std::lock_guard lock(impl_->mutex);
  impl_->machine.refuse(text, code);
}

void FakeGrbl::press_feed_hold_button(bool pressed) {
  std::lock_guard lock(impl_->mutex);
  impl_->machine.hold_button(pressed, Clock::now());
}

void FakeGrbl::press_cycle_start_button() {
  std::lock_guard lock(impl_->mutex);
  impl_->machine.start_button(Clock::now());
}

void FakeGrbl::set_pins(const std::string& pins) {
  std::lock_guard lock(impl_->mutex);
  impl_->machine.set_pins(pins);
}

}  // namespace easel::robot::testing
