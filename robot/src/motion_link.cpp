#include "motion_link.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <vector>

namespace easel::robot::detail {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

struct MotionLink::Impl {
  asio::io_context io;
  tcp::acceptor acceptor{io};
  tcp::socket peer{io};
  std::vector<std::uint8_t> queue;
};

MotionLink::MotionLink() : impl_(std::make_unique<Impl>()) {}
MotionLink::~MotionLink() {
  close();
}

void MotionLink::listen(const std::string& address, std::uint16_t port) {
  close();
  boost::system::error_code ec;
  const auto ip = asio::ip::make_address(address, ec);
  const tcp::endpoint here(ip, port);
  if (!ec) impl_->acceptor.open(here.protocol(), ec);
  if (!ec) impl_->acceptor.set_option(tcp::acceptor::reuse_address(true), ec);
  if (!ec) impl_->acceptor.bind(here, ec);
  if (!ec) impl_->acceptor.listen(4, ec);
  if (!ec) impl_->acceptor.non_blocking(true, ec);
  if (ec) {
    boost::system::error_code ignored;
    impl_->acceptor.close(ignored);
    throw LinkError(ErrorCode::connection_failed, "motion link: cannot listen on " + address + ":" +
                                                      std::to_string(port) + ": " + ec.message());
  }
}

bool MotionLink::listening() const {
  return impl_->acceptor.is_open();
}

std::uint16_t MotionLink::port() const {
  boost::system::error_code ec;
  const auto endpoint = impl_->acceptor.local_endpoint(ec);
  return ec ? 0 : endpoint.port();
}

bool MotionLink::poll_accept(const std::string& controller) {
  if (!impl_->acceptor.is_open()) return false;
  for (;;) {
    tcp::socket incoming(impl_->io);
    boost::system::error_code ec;
    impl_->acceptor.accept(incoming, ec);
    if (ec) return false;  // would_block: nobody waiting
    const auto from = incoming.remote_endpoint(ec);
    if (ec || from.address().to_string() != controller) continue;  // closed as it goes out of scope
    close_peer();
    incoming.non_blocking(true, ec);
    incoming.set_option(tcp::no_delay(true), ec);
    impl_->peer = std::move(incoming);
    return true;
  }
}

bool MotionLink::connected() const {
  return impl_->peer.is_open();
}

void MotionLink::send(std::span<const std::uint8_t> bytes) {
  if (!impl_->peer.is_open()) {
    throw LinkError(ErrorCode::not_connected, "motion link: the control program is not connected");
  }
  impl_->queue.insert(impl_->queue.end(), bytes.begin(), bytes.end());
  flush();
}

bool MotionLink::flush() {
  if (impl_->queue.empty() || !impl_->peer.is_open()) return false;
  boost::system::error_code ec;
  const std::size_t n = impl_->peer.write_some(asio::buffer(impl_->queue), ec);
  if (ec == asio::error::would_block || ec == asio::error::try_again) return true;
  if (ec) {
    close_peer();
    throw LinkError(ErrorCode::connection_failed,
                    "motion link: the control program's connection failed: " + ec.message());
  }
  impl_->queue.erase(impl_->queue.begin(), impl_->queue.begin() + static_cast<std::ptrdiff_t>(n));
  return true;
}

std::size_t MotionLink::queued_bytes() const {
  return impl_->queue.size();
}

void MotionLink::close_peer() {
  impl_->queue.clear();
  if (!impl_->peer.is_open()) return;
  boost::system::error_code ignored;
  impl_->peer.shutdown(tcp::socket::shutdown_both, ignored);
  impl_->peer.close(ignored);
}

void MotionLink::close() {
  close_peer();
  boost::system::error_code ignored;
  if (impl_->acceptor.is_open()) impl_->acceptor.close(ignored);
}

}  // namespace easel::robot::detail
