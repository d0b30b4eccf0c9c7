#include "program_sockets.hpp"

#include <algorithm>
#include <array>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>

namespace easel::robot::testing {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

namespace {
// A controller's receive buffer is bounded: past this the fake stops reading and TCP flow control
// holds the sender back.
constexpr std::size_t kMaxBuffered = 64 * 1024;
}  // namespace

struct ProgramSockets::Link : std::enable_shared_from_this<Link> {
  Link(asio::io_context& io, std::mutex& m) : sock(io), timer(io), mutex(m) {}
  tcp::socket sock;
  asio::steady_timer timer;
  std::mutex& mutex;
  State state = State::connecting;
  bool connected = false;
  bool reading = false;
  std::vector<std::uint8_t> buffer;
  std::size_t max_unread = 0;  ///< the most bytes received and not yet read by the program
  std::array<std::uint8_t, 4096> chunk{};

  void connect(const tcp::endpoint& to, std::chrono::milliseconds timeout) {
    auto self = shared_from_this();
    timer.expires_after(timeout);
    timer.async_wait([self](const boost::system::error_code& ec) {
      if (ec) return;
      std::lock_guard lock(self->mutex);
      if (self->state == State::connecting) self->shut(true);
    });
    sock.async_connect(to, [self](const boost::system::error_code& ec) {
      std::lock_guard lock(self->mutex);
      if (self->state != State::connecting) return;
      self->timer.cancel();
      if (ec) {
        self->shut(true);
        return;
      }
      self->state = State::open;
      self->connected = true;
      self->read_more();
    });
  }

  void read_more() {
    if (reading || state != State::open || buffer.size() >= kMaxBuffered) return;
    reading = true;
    auto self = shared_from_this();
    sock.async_read_some(
        asio::buffer(chunk), [self](const boost::system::error_code& ec, std::size_t n) {
          std::lock_guard lock(self->mutex);
          self->reading = false;
          if (self->state != State::open) return;  // closed here meanwhile
          self->buffer.insert(self->buffer.end(), self->chunk.begin(),
                              self->chunk.begin() + static_cast<std::ptrdiff_t>(n));
          self->max_unread = std::max(self->max_unread, self->buffer.size());
          if (ec) {
            self->shut(false);  // the peer closed: what it sent stays readable
            return;
          }
          self->read_more();
        });
  }

  void shut(bool drop_buffer) {
    state = State::closed;
    boost::system::error_code ignored;
    sock.shutdown(tcp::socket::shutdown_both, ignored);
    sock.close(ignored);
    timer.cancel();
    if (drop_buffer) buffer.clear();
  }
};

ProgramSockets::~ProgramSockets() = default;

void ProgramSockets::open(const std::string& name, const std::string& host, std::uint16_t port,
                          std::chrono::milliseconds timeout) {
  close(name);
  auto link = std::make_shared<Link>(io_, mutex_);
  links_[name] = link;
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(host == "localhost" ? "127.0.0.1" : host, ec);
  if (ec) {
    link->state = State::closed;  // the fake resolves no host names
    return;
  }
  link->connect(tcp::endpoint(address, port), timeout);
}

ProgramSockets::Connect ProgramSockets::connect_result(const std::string& name) const {
  const auto it = links_.find(name);
  if (it == links_.end()) return Connect::failed;
  if (it->second->state == State::connecting) return Connect::pending;
  return it->second->connected ? Connect::succeeded : Connect::failed;
}

ProgramSockets::Read ProgramSockets::read_ints(const std::string& name, std::size_t n,
                                               std::vector<std::int32_t>& out) {
  const auto it = links_.find(name);
  if (it == links_.end()) return Read::failed;
  Link& link = *it->second;
  if (link.buffer.size() < 4 * n) return link.state == State::closed ? Read::failed : Read::waiting;
  out.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* b = link.buffer.data() + 4 * i;
    out.push_back(static_cast<std::int32_t>(static_cast<std::uint32_t>(b[0]) << 24 |
                                            static_cast<std::uint32_t>(b[1]) << 16 |
                                            static_cast<std::uint32_t>(b[2]) << 8 | b[3]));
  }
  link.buffer.erase(link.buffer.begin(), link.buffer.begin() + static_cast<std::ptrdiff_t>(4 * n));
  link.read_more();
  return Read::ready;
}

void ProgramSockets::close(const std::string& name) {
  const auto it = links_.find(name);
  if (it == links_.end()) return;
  it->second->shut(true);
  closed_max_unread_ = std::max(closed_max_unread_, it->second->max_unread);
  links_.erase(it);
}

std::size_t ProgramSockets::max_unread_bytes() const {
  std::size_t most = closed_max_unread_;
  for (const auto& [name, link] : links_)
    most = std::max(most, link->max_unread);
  return most;
}

void ProgramSockets::close_all() {
  for (auto& [name, link] : links_) {
    link->shut(true);
    closed_max_unread_ = std::max(closed_max_unread_, link->max_unread);
  }
  links_.clear();
}

}  // namespace easel::robot::testing
