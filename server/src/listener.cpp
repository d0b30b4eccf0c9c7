#include "listener.hpp"

#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core/bind_handler.hpp>

#include "http_session.hpp"

namespace easel::server {
namespace net = boost::asio;
namespace beast = boost::beast;

Listener::Listener(net::io_context& ioc, const net::ip::tcp::endpoint& endpoint, ServerContext& ctx)
    : ioc_(ioc), acceptor_(net::make_strand(ioc)), ctx_(ctx) {
  acceptor_.open(endpoint.protocol());
  acceptor_.set_option(net::socket_base::reuse_address(true));
  acceptor_.bind(endpoint);
  acceptor_.listen(net::socket_base::max_listen_connections);
  port_ = acceptor_.local_endpoint().port();
}

void Listener::run() {
  net::post(acceptor_.get_executor(), [self = shared_from_this()] { self->accept(); });
}

void Listener::stop() {
  net::post(acceptor_.get_executor(), [self = shared_from_this()] {
    beast::error_code ec;
    self->acceptor_.close(ec);
  });
}

void Listener::accept() {
  acceptor_.async_accept(net::make_strand(ioc_),
                         beast::bind_front_handler(&Listener::on_accept, shared_from_this()));
}

void Listener::on_accept(beast::error_code ec, net::ip::tcp::socket socket) {
  if (ec == net::error::operation_aborted || !acceptor_.is_open()) return;
  if (!ec) admit(std::move(socket));
  accept();
}

void Listener::admit(net::ip::tcp::socket socket) {
  // Refusals with a 503 a client may hold beyond its share; more are closed at once.
  constexpr std::size_t kRefusalsPerClient = 16;
  beast::error_code ec;
  const auto peer = socket.remote_endpoint(ec);
  ClientSlot slot;
  if (!ec) {
    slot = ctx_.clients.take(peer.address());
  }
  const std::size_t share = ctx_.options.http.max_connections_per_client != 0
                                ? ctx_.options.http.max_connections_per_client
                                : std::max<std::size_t>(1, ctx_.options.http.max_connections / 2);
  if (ec || ctx_.open_connections.load() >= ctx_.options.http.max_connections ||
      slot->rank() > share + kRefusalsPerClient) {
    ++ctx_.metrics.rejected_connections;
    beast::error_code ignored;
    socket.close(ignored);
    return;
  }
  const bool over_share = slot->rank() > share;
  auto session =
      std::make_shared<HttpSession>(std::move(socket), ctx_, std::move(slot), over_share);
  ctx_.connections.add(session);
  session->run();
}

}  // namespace easel::server
