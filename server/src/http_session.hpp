#pragma once
// One HTTP/1.1 connection (the Beast 1.74 advanced-server shape): a per-connection strand, one
// outstanding read and one outstanding write, the session kept alive by the handlers it has
// pending. The header is read first so limits and framing are checked before any body byte is
// accepted. Long requests (runs_long) are handled on the blocking pool and answered back on the
// strand, so the I/O threads never wait on a calibration or an upload's checks.

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/empty_body.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/http/string_body.hpp>
#include <memory>
#include <optional>

#include "context.hpp"

namespace easel::server {

class HttpSession final : public Closable, public std::enable_shared_from_this<HttpSession> {
 public:
  /// `over_share`: the client holds more than its share of connections; its first request is
  /// answered 503 and the connection closed.
  HttpSession(boost::asio::ip::tcp::socket&& socket, ServerContext& ctx, ClientSlot slot,
              bool over_share = false);
  ~HttpSession() override;
  void run();
  void shut() override;

 private:
  void read_header();
  void on_header(boost::beast::error_code ec, std::size_t bytes);
  void read_body();
  void on_body(boost::beast::error_code ec, std::size_t bytes);
  /// The router's answer (thread-safe: called on the I/O threads and on the blocking pool).
  [[nodiscard]] Reply route(const Request& req) const;
  void send(Reply reply, unsigned version, bool keep_alive);
  /// HEAD: the headers the GET would get, its Content-Length included, and no body.
  void send_head(Reply reply, unsigned version, bool keep);
  void on_write(bool close, boost::beast::error_code ec, std::size_t bytes);
  void close_gracefully();
  void drain();

  boost::beast::tcp_stream stream_;
  boost::beast::flat_buffer buffer_;
  ServerContext& ctx_;
  ClientSlot slot_;  // given to the WebSocket session an upgrade makes
  bool over_share_;
  std::optional<boost::beast::http::request_parser<boost::beast::http::empty_body>> header_parser_;
  std::optional<boost::beast::http::request_parser<boost::beast::http::string_body>> body_parser_;
  std::shared_ptr<void> response_;  // the message being written; must outlive async_write
  std::array<char, 4096> drain_buffer_{};
  bool shut_ = false;
};

}  // namespace easel::server
