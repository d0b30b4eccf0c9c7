#include "http_session.hpp"

#include <algorithm>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/execution/outstanding_work.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/prefer.hpp>
#include <boost/beast/core/bind_handler.hpp>
#include <boost/beast/core/string.hpp>
#include <boost/beast/http/empty_body.hpp>
#include <boost/beast/http/file_body.hpp>
#include <boost/beast/http/read.hpp>
#include <boost/beast/http/write.hpp>
#include <boost/beast/version.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <filesystem>

#include "request_checks.hpp"
#include "websocket_session.hpp"

namespace easel::server {
namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;

HttpSession::HttpSession(net::ip::tcp::socket&& socket, ServerContext& ctx, ClientSlot slot,
                         bool over_share)
    : stream_(std::move(socket)), ctx_(ctx), slot_(std::move(slot)), over_share_(over_share) {
  ++ctx_.open_connections;
  ++ctx_.metrics.http_connections;
}

HttpSession::~HttpSession() {
  --ctx_.open_connections;
  --ctx_.metrics.http_connections;
}

void HttpSession::run() {
  net::dispatch(stream_.get_executor(),
                beast::bind_front_handler(&HttpSession::read_header, shared_from_this()));
}

void HttpSession::shut() {
  net::post(stream_.get_executor(), [self = shared_from_this()] {
    self->shut_ = true;
    beast::error_code ec;
    // Cancels the pending read of an idle keep-alive connection; a response being written finishes
    // first because on_write checks shut_.
    if (!self->response_) self->stream_.socket().shutdown(net::ip::tcp::socket::shutdown_both, ec);
  });
}

void HttpSession::read_header() {
  if (shut_) return close_gracefully();
  header_parser_.emplace();
  header_parser_->header_limit(static_cast<std::uint32_t>(ctx_.options.http.header_bytes));
  // The header parser already compares Content-Length with its body limit; the route's own limit is
  // applied in on_header, so this one only has to admit the largest route.
  header_parser_->body_limit(
      std::max(ctx_.options.http.upload_body_bytes, ctx_.options.http.small_body_bytes));
  body_parser_.reset();
  // A refused connection gets a moment to send its request, not the whole read timeout.
  stream_.expires_after(over_share_ ? std::min<std::chrono::milliseconds>(
                                          ctx_.options.http.read_timeout, std::chrono::seconds(2))
                                    : ctx_.options.http.read_timeout);
  http::async_read_header(stream_, buffer_, *header_parser_,
                          beast::bind_front_handler(&HttpSession::on_header, shared_from_this()));
}

void HttpSession::on_header(beast::error_code ec, std::size_t /*bytes*/) {
  if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
      ec == net::error::operation_aborted || ec == net::error::connection_reset ||
      ec == net::error::eof) {
    return close_gracefully();
  }
  if (ec == http::error::body_limit) {
    auto r = problem_reply(413, "body-too-large", "Request body too large",
                           "the body is larger than the largest upload this server takes", "");
    r.close = true;
    return send(std::move(r), 11, false);
  }
  if (ec == http::error::header_limit) {
    auto r = problem_reply(431, "header-too-large", "Request header fields too large",
                           "the request header is larger than " +
                               std::to_string(ctx_.options.http.header_bytes) + " bytes",
                           "");
    r.close = true;
    return send(std::move(r), 11, false);
  }
  if (ec) {
    auto r = problem_reply(400, "malformed-request", "Malformed request",
                           "the request cannot be parsed: " + ec.message(), "");
    r.close = true;
    return send(std::move(r), 11, false);
  }
  const auto& header = header_parser_->get();
  if (over_share_) {
    auto r = problem_reply(503, "too-many-connections", "Too many connections",
                           "this client already holds its share of the server's connections; "
                           "close idle ones and try again",
                           std::string(header.target()));
    r.headers.emplace_back("Retry-After", "1");
    r.close = true;
    return send(std::move(r), header.version(), false);
  }
  if (auto bad = check_framing(header)) return send(std::move(*bad), header.version(), false);

  if (beast::websocket::is_upgrade(header)) {
    auto target = ctx_.router.upgrade_target(header);
    if (auto* refuse = std::get_if<Reply>(&target)) {
      refuse->close = true;
      return send(std::move(*refuse), header.version(), false);
    }
    std::make_shared<WebSocketSession>(stream_.release_socket(), ctx_, std::move(slot_),
                                       std::get<EventStreamTarget>(std::move(target)))
        ->run(header_parser_->release());
    return;
  }

  const std::size_t limit = body_limit_for(header, ctx_.options.http.upload_body_bytes,
                                           ctx_.options.http.small_body_bytes);
  if (const auto length = header_parser_->content_length(); length && *length > limit) {
    auto r = problem_reply(413, "body-too-large", "Request body too large",
                           "the body is " + std::to_string(*length) + " bytes; the limit here is " +
                               std::to_string(limit),
                           std::string(header.target()));
    r.close = true;
    return send(std::move(r), header.version(), false);
  }
  const bool expect_continue = beast::iequals(header[http::field::expect], "100-continue");
  body_parser_.emplace(std::move(*header_parser_));
  body_parser_->body_limit(limit);  // always numeric: body_limit(none) is broken in 1.74 (#2070)
  if (expect_continue) {
    // Tell the client to send the body now that the header passed every check.
    auto cont = std::make_shared<http::response<http::empty_body>>(http::status::continue_, 11);
    response_ = cont;
    stream_.expires_after(ctx_.options.http.write_timeout);
    http::async_write(stream_, *cont,
                      [self = shared_from_this()](beast::error_code wec, std::size_t) {
                        self->response_.reset();
                        if (wec) return;
                        self->read_body();
                      });
    return;
  }
  read_body();
}

void HttpSession::read_body() {
  stream_.expires_after(ctx_.options.http.body_timeout);
  http::async_read(stream_, buffer_, *body_parser_,
                   beast::bind_front_handler(&HttpSession::on_body, shared_from_this()));
}

void HttpSession::on_body(beast::error_code ec, std::size_t /*bytes*/) {
  const std::string target(body_parser_->get().target());
  if (ec == http::error::body_limit) {
    auto r = problem_reply(413, "body-too-large", "Request body too large",
                           "the body is larger than the limit of this resource", target);
    r.close = true;
    return send(std::move(r), 11, false);
  }
  if (ec == beast::error::timeout || ec == http::error::end_of_stream ||
      ec == net::error::connection_reset || ec == net::error::eof) {
    return close_gracefully();
  }
  if (ec) {
    auto r = problem_reply(400, "malformed-request", "Malformed request",
                           "the request body cannot be parsed: " + ec.message(), target);
    r.close = true;
    return send(std::move(r), 11, false);
  }
  auto req = std::make_shared<Request>(body_parser_->release());
  if (!runs_long(*req)) {
    Reply reply = route(*req);
    return send(std::move(reply), req->version(), req->keep_alive());
  }
  if (static_cast<std::size_t>(ctx_.metrics.blocking_requests.fetch_add(1)) >=
      ctx_.options.http.max_blocking_requests) {
    --ctx_.metrics.blocking_requests;
    auto r = problem_reply(503, "busy", "Server busy",
                           "already " + std::to_string(ctx_.options.http.max_blocking_requests) +
                               " uploads, calibrations or captures are being handled; try again",
                           target);
    r.headers.emplace_back("Retry-After", "1");
    return send(std::move(r), req->version(), req->keep_alive());
  }
  // The answer comes back to this session's strand; the tracked executor keeps the I/O context
  // running meanwhile (no operation of the session is pending while the pool works).
  auto home = net::prefer(stream_.get_executor(), net::execution::outstanding_work.tracked);
  net::post(ctx_.blocking, [self = shared_from_this(), req, home = std::move(home)]() mutable {
    Reply reply = self->route(*req);
    --self->ctx_.metrics.blocking_requests;
    net::post(home, [self, req, reply = std::move(reply)]() mutable {
      self->send(std::move(reply), req->version(), req->keep_alive());
    });
  });
}

Reply HttpSession::route(const Request& req) const {
  try {
    return ctx_.router.handle(req);
  } catch (const std::exception& e) {
    return problem_reply(500, "internal", "Internal error", e.what(), std::string(req.target()));
  }
}

void HttpSession::send(Reply reply, unsigned version, bool keep_alive) {
  const bool keep = keep_alive && !reply.close && !shut_ && !ctx_.stopping.load();
  auto finish = [&](auto& res) {
    res.version(version);
    res.set(http::field::server, "easel");
    if (!reply.content_type.empty()) res.set(http::field::content_type, reply.content_type);
    for (const auto& [name, value] : reply.headers)
      res.set(name, value);
    res.keep_alive(keep);
    res.prepare_payload();
  };
  ctx_.metrics.count_response(reply.status);
  if (reply.head_only) return send_head(std::move(reply), version, keep);
  stream_.expires_after(ctx_.options.http.write_timeout);
  if (reply.file) {
    http::file_body::value_type body;
    beast::error_code ec;
    body.open(reply.file->c_str(), beast::file_mode::scan, ec);
    if (!ec) {
      auto res = std::make_shared<http::response<http::file_body>>(
          static_cast<http::status>(reply.status), version, std::move(body));
      finish(*res);
      response_ = res;
      http::async_write(
          stream_, *res,
          beast::bind_front_handler(&HttpSession::on_write, shared_from_this(), res->need_eof()));
      return;
    }
    reply = problem_reply(404, "not-found", "Not found", "the artifact cannot be opened", "");
  }
  auto res = std::make_shared<http::response<http::string_body>>(
      static_cast<http::status>(reply.status), version, std::move(reply.body));
  finish(*res);
  response_ = res;
  http::async_write(
      stream_, *res,
      beast::bind_front_handler(&HttpSession::on_write, shared_from_this(), res->need_eof()));
}

void HttpSession::send_head(Reply reply, unsigned version, bool keep) {
  std::uint64_t length = reply.body.size();
  if (reply.file) {
    std::error_code ec;
    length = std::filesystem::file_size(*reply.file, ec);
    if (ec) {
      reply = problem_reply(404, "not-found", "Not found", "the artifact cannot be opened", "");
      length = reply.body.size();
    }
  }
  auto res = std::make_shared<http::response<http::empty_body>>(
      static_cast<http::status>(reply.status), version);
  res->set(http::field::server, "easel");
  if (!reply.content_type.empty()) res->set(http::field::content_type, reply.content_type);
  for (const auto& [name, value] : reply.headers)
    res->set(name, value);
  res->keep_alive(keep);
  res->content_length(length);
  response_ = res;
  http::async_write(
      stream_, *res,
      beast::bind_front_handler(&HttpSession::on_write, shared_from_this(), res->need_eof()));
}

void HttpSession::on_write(bool close, beast::error_code ec, std::size_t /*bytes*/) {
  response_.reset();
  if (ec) return;
  if (close || shut_) return close_gracefully();
  read_header();
}

void HttpSession::close_gracefully() {
  beast::error_code ec;
  stream_.socket().shutdown(net::ip::tcp::socket::shutdown_send, ec);
  if (ec) return;
  // Read what the client still sends (e.g. a refused body) so closing does not reset the connection
  // before the client has read our answer.
  stream_.expires_after(std::chrono::seconds(2));
  drain();
}

void HttpSession::drain() {
  stream_.async_read_some(net::buffer(drain_buffer_),
                          [self = shared_from_this()](beast::error_code ec, std::size_t) {
                            if (!ec) self->drain();
                          });
}

}  // namespace easel::server
