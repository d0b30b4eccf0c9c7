#include "timed_socket.hpp"

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read_until.hpp>
#include <boost/asio/write.hpp>

namespace easel::robot::detail {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

struct TimedSocket::Impl {
  explicit Impl(std::string p) : peer(std::move(p)), socket(io) {}
  void run(Millis timeout, const char* operation, const std::function<void()>& cancel_extra = {});
  [[noreturn]] void fail(const boost::system::error_code& ec, const char* operation);

  std::string peer;
  asio::io_context io;
  tcp::socket socket;
  std::string line_buffer;
};

TimedSocket::TimedSocket(std::string peer) : impl_(std::make_unique<Impl>(std::move(peer))) {}
TimedSocket::~TimedSocket() = default;

bool TimedSocket::is_open() const {
  return impl_->socket.is_open();
}

std::size_t TimedSocket::available() const {
  boost::system::error_code ec;
  const std::size_t n = impl_->socket.available(ec);
  return ec ? 0 : n;
}

std::string TimedSocket::local_address() const {
  boost::system::error_code ec;
  const auto endpoint = impl_->socket.local_endpoint(ec);
  return ec ? std::string() : endpoint.address().to_string();
}

std::string TimedSocket::remote_address() const {
  boost::system::error_code ec;
  const auto endpoint = impl_->socket.remote_endpoint(ec);
  return ec ? std::string() : endpoint.address().to_string();
}

void TimedSocket::Impl::run(Millis timeout, const char* operation,
                            const std::function<void()>& cancel_extra) {
  io.restart();
  io.run_for(timeout);
  if (!io.stopped()) {
    // The operation is still pending: cancel it and let its handler run before reporting.
    boost::system::error_code ignored;
    socket.close(ignored);
    if (cancel_extra) cancel_extra();
    io.restart();
    io.run();
    throw LinkError(
        ErrorCode::timeout,
        peer + ": no answer within " + std::to_string(timeout.count()) + " ms (" + operation + ")");
  }
}

void TimedSocket::Impl::fail(const boost::system::error_code& ec, const char* operation) {
  boost::system::error_code ignored;
  socket.close(ignored);
  if (ec == asio::error::eof || ec == asio::error::connection_reset) {
    throw LinkError(ErrorCode::connection_failed,
                    peer + ": the peer closed the connection (" + operation + ")");
  }
  throw LinkError(ErrorCode::connection_failed,
                  peer + ": " + operation + " failed: " + ec.message());
}

void TimedSocket::connect(const std::string& host, std::uint16_t port, Millis timeout) {
  close();
  impl_->line_buffer.clear();
  tcp::resolver resolver(impl_->io);
  boost::system::error_code result = asio::error::would_block;
  resolver.async_resolve(host, std::to_string(port),
                         [&](const boost::system::error_code& ec, tcp::resolver::results_type eps) {
                           if (ec) {
                             result = ec;
                             return;
                           }
                           asio::async_connect(impl_->socket, eps,
                                               [&](const boost::system::error_code& ec2,
                                                   const tcp::endpoint&) { result = ec2; });
                         });
  impl_->run(timeout, "connect", [&] { resolver.cancel(); });
  if (result) {
    throw LinkError(ErrorCode::connection_failed, impl_->peer + ": cannot connect to " + host +
                                                      ":" + std::to_string(port) + ": " +
                                                      result.message());
  }
  impl_->socket.set_option(tcp::no_delay(true));
}

void TimedSocket::write(std::span<const std::uint8_t> bytes, Millis timeout) {
  if (!impl_->socket.is_open())
    throw LinkError(ErrorCode::not_connected, impl_->peer + ": not connected");
  boost::system::error_code result = asio::error::would_block;
  asio::async_write(impl_->socket, asio::buffer(bytes.data(), bytes.size()),
                    [&](const boost::system::error_code& ec, std::size_t) { result = ec; });
  impl_->run(timeout, "write");
  if (result) impl_->fail(result, "write");
}

void TimedSocket::write(const std::string& text, Millis timeout) {
  write(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()),
                                      text.size()),
        timeout);
}

void TimedSocket::read_some(std::vector<std::uint8_t>& out, Millis timeout) {
  if (!impl_->socket.is_open())
    throw LinkError(ErrorCode::not_connected, impl_->peer + ": not connected");
  std::array<std::uint8_t, 4096> chunk{};
  boost::system::error_code result = asio::error::would_block;
  std::size_t got = 0;
  impl_->socket.async_read_some(asio::buffer(chunk),
                                [&](const boost::system::error_code& ec, std::size_t n) {
                                  result = ec;
                                  got = n;
                                });
  impl_->run(timeout, "read");
  if (result) impl_->fail(result, "read");
  out.insert(out.end(), chunk.begin(), chunk.begin() + static_cast<std::ptrdiff_t>(got));
}

std::string TimedSocket::read_line(Millis timeout, std::size_t max_length) {
  if (!impl_->socket.is_open())
    throw LinkError(ErrorCode::not_connected, impl_->peer + ": not connected");
  boost::system::error_code result = asio::error::would_block;
  std::size_t n = 0;
  asio::async_read_until(impl_->socket, asio::dynamic_buffer(impl_->line_buffer, max_length), '\n',
                         [&](const boost::system::error_code& ec, std::size_t len) {
                           result = ec;
                           n = len;
                         });
  impl_->run(timeout, "read line");
  if (result == asio::error::not_found) {
    close();
    throw LinkError(ErrorCode::protocol_error, impl_->peer + ": reply line longer than " +
                                                   std::to_string(max_length) + " bytes");
  }
  if (result) impl_->fail(result, "read line");
  std::string line = impl_->line_buffer.substr(0, n);
  impl_->line_buffer.erase(0, n);
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r'))
    line.pop_back();
  return line;
}

void TimedSocket::shutdown_send() {
  boost::system::error_code ignored;
  impl_->socket.shutdown(tcp::socket::shutdown_send, ignored);
}

void TimedSocket::close() {
  boost::system::error_code ignored;
  if (impl_->socket.is_open()) {
    impl_->socket.shutdown(tcp::socket::shutdown_both, ignored);
    impl_->socket.close(ignored);
  }
}

}  // namespace easel::robot::detail
