#include "grbl_link.hpp"

#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

namespace easel::robot::detail {
namespace {

using Clock = std::chrono::steady_clock;

std::string errno_text() {
  return std::strerror(errno);
}

int remaining_ms(Clock::time_point until) {
  const auto left = std::chrono::duration_cast<Millis>(until - Clock::now()).count();
  return left < 0 ? 0 : static_cast<int>(left);
}

/// Non-blocking connect to one address, finished within the deadline; the fd or −1 with `problem`.
int connect_one(const addrinfo& ai, Clock::time_point until, std::string& problem) {
  const int fd =
      ::socket(ai.ai_family, ai.ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, ai.ai_protocol);
  if (fd < 0) {
    problem = errno_text();
    return -1;
  }
  if (::connect(fd, ai.ai_addr, ai.ai_addrlen) != 0 && errno != EINPROGRESS) {
    problem = errno_text();
    ::close(fd);
    return -1;
  }
  pollfd p{fd, POLLOUT, 0};
  const int ready = ::poll(&p, 1, remaining_ms(until));
  int error = 0;
  socklen_t length = sizeof error;
  if (ready <= 0) {
    problem = ready == 0 ? "no answer" : errno_text();
  } else if (::getsockopt(fd, SOL_SOCKET, SO_ERROR, &error, &length) != 0 || error != 0) {
    problem = std::strerror(error != 0 ? error : errno);
  } else {
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    return fd;
  }
  ::close(fd);
  return -1;
}

}  // namespace

unsigned serial_speed(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    default:
      throw std::invalid_argument("serial baud rate " + std::to_string(baud) +
                                  " is not one of 9600, 19200, 38400, 57600, 115200, 230400");
  }
}

GrblLink::~GrblLink() {
  close();
}

void GrblLink::open_tcp(const std::string& host, std::uint16_t port, Millis timeout) {
  close();
  peer_ = "GRBL at " + host + ":" + std::to_string(port);
  serial_ = false;
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (const int rc = ::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found);
      rc != 0) {
    throw LinkError(ErrorCode::connection_failed,
                    peer_ + ": cannot resolve '" + host + "': " + ::gai_strerror(rc));
  }
  const auto until = Clock::now() + timeout;
  std::string problem = "no address";
  int fd = -1;
  for (const addrinfo* ai = found; ai != nullptr && fd < 0; ai = ai->ai_next) {
    fd = connect_one(*ai, until, problem);
  }
  ::freeaddrinfo(found);
  if (fd < 0) {
    const ErrorCode code =
        problem == "no answer" ? ErrorCode::timeout : ErrorCode::connection_failed;
    throw LinkError(code, peer_ + ": cannot connect: " + problem);
  }
  std::lock_guard lock(mutex_);
  fd_ = fd;
}

void GrblLink::open_serial(const std::string& device, int baud) {
  close();
  peer_ = "GRBL on " + device;
  serial_ = true;
  const unsigned speed = serial_speed(baud);
  const int fd = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    throw LinkError(ErrorCode::connection_failed, peer_ + ": cannot open: " + errno_text());
  }
  termios tty{};
  if (::tcgetattr(fd, &tty) != 0) {
    const std::string why = errno_text();
    ::close(fd);
    throw LinkError(ErrorCode::connection_failed, peer_ + ": not a serial device: " + why);
  }
  ::cfmakeraw(&tty);
  tty.c_cflag |= CLOCAL | CREAD;
  tty.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS | PARENB);
  tty.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tty.c_cc[VMIN] = 0;
  tty.c_cc[VTIME] = 0;
  ::cfsetispeed(&tty, static_cast<speed_t>(speed));
  ::cfsetospeed(&tty, static_cast<speed_t>(speed));
  if (::tcsetattr(fd, TCSANOW, &tty) != 0) {
    const std::string why = errno_text();
    ::close(fd);
    throw LinkError(ErrorCode::connection_failed,
                    peer_ + ": cannot set " + std::to_string(baud) + " baud raw mode: " + why);
  }
  ::tcflush(fd, TCIOFLUSH);
  std::lock_guard lock(mutex_);
  fd_ = fd;
}

void GrblLink::fail(const std::string& what) {
  close_locked();
  throw LinkError(ErrorCode::connection_failed, peer_ + ": " + what);
}

void GrblLink::write(std::string_view bytes, Millis timeout) {
  std::lock_guard lock(mutex_);
  if (fd_ < 0) {
    throw LinkError(ErrorCode::not_connected, peer_ + ": not connected");
  }
  const auto until = Clock::now() + timeout;
  while (!bytes.empty()) {
    const int fd = fd_;
    const ssize_t n = serial_ ? ::write(fd, bytes.data(), bytes.size())
                              : ::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    if (n > 0) {
      bytes.remove_prefix(static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
      fail("write failed: " + errno_text());
    }
    pollfd p{fd, POLLOUT, 0};
    if (::poll(&p, 1, remaining_ms(until)) == 0) {
      close_locked();
      throw LinkError(ErrorCode::timeout, peer_ + ": write not taken within " +
                                              std::to_string(timeout.count()) + " ms");
    }
    if ((p.revents & (POLLERR | POLLHUP)) != 0) {
      fail("the link closed (write)");
    }
  }
}

std::string GrblLink::read_some(Millis timeout) {
  const int fd = fd_;
  if (fd < 0) {
    throw LinkError(ErrorCode::not_connected, peer_ + ": not connected");
  }
  pollfd p{fd, POLLIN, 0};
  const int ready = ::poll(&p, 1, static_cast<int>(timeout.count()));
  if (ready < 0 && errno != EINTR) {
    std::lock_guard lock(mutex_);
    fail("poll failed: " + errno_text());
  }
  if (ready <= 0) {
    return {};
  }
  char buffer[4096];
  const ssize_t n = ::read(fd, buffer, sizeof buffer);
  if (n > 0) {
    return std::string(buffer, static_cast<std::size_t>(n));
  }
  if (n == 0 && (!serial_ || (p.revents & POLLHUP) != 0)) {
    std::lock_guard lock(mutex_);
    fail("the peer closed the connection");
  }
  if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
    const std::string why = errno_text();
    std::lock_guard lock(mutex_);
    fail("read failed: " + why);
  }
  return {};
}

void GrblLink::close() {
  std::lock_guard lock(mutex_);
  close_locked();
}

void GrblLink::close_locked() {
  const int fd = fd_.exchange(-1);
  if (fd >= 0) {
    if (!serial_) {
      ::shutdown(fd, SHUT_RDWR);
    }
    ::close(fd);
  }
}

}  // namespace easel::robot::detail
