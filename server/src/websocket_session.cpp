#include "websocket_session.hpp"

#include <algorithm>
#include <boost/asio/buffer.hpp>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/core/bind_handler.hpp>
#include <boost/beast/websocket/stream_base.hpp>
#include <limits>

namespace easel::server {
namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;

WebSocketSession::WebSocketSession(net::ip::tcp::socket&& socket, ServerContext& ctx,
                                   ClientSlot slot, EventStreamTarget target)
    : ws_(std::move(socket)),
      write_timer_(ws_.get_executor()),
      ctx_(ctx),
      slot_(std::move(slot)),
      target_(std::move(target)) {
  ++ctx_.open_connections;
}

WebSocketSession::~WebSocketSession() {
  ctx_.metrics.websocket_queued_bytes -= static_cast<long>(queued_bytes_);
  --ctx_.open_connections;
  if (accepted_) --ctx_.metrics.websocket_clients;
}

void WebSocketSession::run(beast::http::request<beast::http::empty_body> req) {
  ctx_.connections.add(shared_from_this());
  // The WebSocket layer keeps its own timers; the TCP stream's would also fire on idle reads.
  beast::get_lowest_layer(ws_).expires_never();
  websocket::stream_base::timeout timeout{};
  timeout.handshake_timeout = std::chrono::seconds(10);
  timeout.idle_timeout = ctx_.options.websocket.idle_timeout;
  timeout.keep_alive_pings = true;  // a ping after half the idle time; no answer closes
  ws_.set_option(timeout);
  ws_.read_message_max(ctx_.options.websocket.max_message_bytes);
  ws_.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& res) { res.set(beast::http::field::server, "easel"); }));
  net::dispatch(ws_.get_executor(), [self = shared_from_this(), req = std::move(req)]() mutable {
    self->ws_.async_accept(req, beast::bind_front_handler(&WebSocketSession::on_accept, self));
  });
}

void WebSocketSession::on_accept(beast::error_code ec) {
  if (ec) return;
  accepted_ = true;
  ++ctx_.metrics.websocket_clients;
  if (ctx_.stopping.load()) return start_close(websocket::close_code::going_away, "shutting down");
  // Subscribing on the strand: live frames posted from now on queue behind the replay.
  auto sub = ctx_.hub.subscribe(shared_from_this(), target_.job, target_.since);
  for (auto& f : sub.replay)
    enqueue(std::move(f));
  read_loop();
  write_next();
}

void WebSocketSession::deliver(FramePtr frame) {
  net::post(ws_.get_executor(), [self = shared_from_this(), frame = std::move(frame)]() mutable {
    self->enqueue(std::move(frame));
    self->write_next();
  });
}

void WebSocketSession::go_away() {
  net::post(ws_.get_executor(), [self = shared_from_this()] {
    self->start_close(websocket::close_code::going_away, "server shutting down");
  });
}

void WebSocketSession::enqueue(FramePtr frame) {
  if (closed_ || closing_) return;
  if (frame->snapshot) {
    if (snapshot_) ++ctx_.metrics.dropped_snapshots;
    snapshot_ = std::move(frame);
    return;
  }
  if (frame->arm) {
    const auto same_job = std::find_if(arm_states_.begin(), arm_states_.end(),
                                       [&](const FramePtr& f) { return f->job == frame->job; });
    if (same_job == arm_states_.end()) {
      arm_states_.push_back(std::move(frame));
    } else {
      ++ctx_.metrics.dropped_arm_states;
      *same_job = std::move(frame);
    }
    return;
  }
  const std::size_t size = frame->text->size();
  if (queued_bytes_ + size > ctx_.options.websocket.max_queued_bytes) {
    // Events are never dropped silently: the client learns where it is and resumes over ?since=.
    ++ctx_.metrics.slow_clients_closed;
    const std::uint64_t resume = events_.empty() ? frame->seq - 1 : events_.front()->seq - 1;
    drop_queue();
    return start_close(websocket::close_code::policy_error,
                       "client too slow; reconnect with since=" + std::to_string(resume));
  }
  queued_bytes_ += size;
  ctx_.metrics.websocket_queued_bytes += static_cast<long>(size);
  events_.push_back(std::move(frame));
}

void WebSocketSession::drop_queue() {
  ctx_.metrics.websocket_queued_bytes -= static_cast<long>(queued_bytes_);
  queued_bytes_ = 0;
  events_.clear();
  snapshot_.reset();
  arm_states_.clear();
}

void WebSocketSession::start_close(websocket::close_code code, const std::string& reason) {
  if (closed_ || closing_ || !accepted_) {
    if (!accepted_) {
      beast::error_code ec;
      beast::get_lowest_layer(ws_).socket().close(ec);
    }
    return;
  }
  closing_ = true;
  close_reason_ = websocket::close_reason(code, reason);
  write_next();
}

void WebSocketSession::write_next() {
  if (writing_ || closed_ || !accepted_) return;
  FramePtr next;
  // The pending frame with the lowest seq goes first, so a client always sees seq increase: a
  // latest-wins frame (an arm state, the snapshot) keeps its place among the events rather than
  // waiting behind all of them (it used to arrive after newer events: seq 1052, then 1046).
  std::uint64_t lowest = std::numeric_limits<std::uint64_t>::max();
  if (!events_.empty()) lowest = events_.front()->seq;
  auto arm = arm_states_.end();
  if (!closing_) {
    arm = std::min_element(arm_states_.begin(), arm_states_.end(),
                           [](const FramePtr& a, const FramePtr& b) { return a->seq < b->seq; });
  }
  const bool arm_first = arm != arm_states_.end() && (*arm)->seq < lowest;
  if (arm_first) lowest = (*arm)->seq;
  const bool snapshot_first = snapshot_ && !closing_ && snapshot_->seq < lowest;
  if (snapshot_first) {
    next = std::move(snapshot_);
    snapshot_.reset();
  } else if (arm_first) {
    next = std::move(*arm);
    arm_states_.erase(arm);
  } else if (!events_.empty()) {
    next = std::move(events_.front());
    events_.pop_front();
    queued_bytes_ -= next->text->size();
    ctx_.metrics.websocket_queued_bytes -= static_cast<long>(next->text->size());
  } else if (closing_) {
    // async_close is a write too: it only starts once no frame is being written.
    closed_ = true;
    writing_ = true;
    ws_.async_close(close_reason_, [self = shared_from_this()](beast::error_code) {
      self->writing_ = false;
      self->write_timer_.cancel();
    });
    return;
  } else {
    return;
  }
  in_flight_ = std::move(next);
  in_flight_binary_ = false;
  writing_ = true;
  const std::uint64_t generation = ++write_generation_;
  write_timer_.expires_after(ctx_.options.websocket.write_timeout);
  write_timer_.async_wait([self = shared_from_this(), generation](beast::error_code ec) {
    if (ec || !self->writing_ || generation != self->write_generation_) return;
    // The client stopped reading: the write would wait for the idle timeout (minutes). Cut it.
    ++self->ctx_.metrics.slow_clients_closed;
    self->closed_ = true;
    self->drop_queue();
    beast::error_code ignored;
    beast::get_lowest_layer(self->ws_).socket().close(ignored);
  });
  ws_.text(true);
  ws_.async_write(net::buffer(*in_flight_->text),
                  beast::bind_front_handler(&WebSocketSession::on_write, shared_from_this()));
}

void WebSocketSession::on_write(beast::error_code ec, std::size_t /*bytes*/) {
  if (ec) {
    closed_ = true;
    writing_ = false;
    write_timer_.cancel();
    return;
  }
  if (in_flight_->snapshot && !in_flight_binary_) {
    // The PNG goes right after the JSON event that describes it, under the same deadline
    // generation.
    in_flight_binary_ = true;
    const std::uint64_t generation = ++write_generation_;
    write_timer_.expires_after(ctx_.options.websocket.write_timeout);
    write_timer_.async_wait([self = shared_from_this(), generation](beast::error_code tec) {
      if (tec || !self->writing_ || generation != self->write_generation_) return;
      ++self->ctx_.metrics.slow_clients_closed;
      self->closed_ = true;
      self->drop_queue();
      beast::error_code ignored;
      beast::get_lowest_layer(self->ws_).socket().close(ignored);
    });
    ws_.binary(true);
    ws_.async_write(net::buffer(*in_flight_->binary),
                    beast::bind_front_handler(&WebSocketSession::on_write, shared_from_this()));
    return;
  }
  writing_ = false;
  ++write_generation_;
  write_timer_.cancel();
  in_flight_.reset();
  write_next();
}

void WebSocketSession::read_loop() {
  ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
    if (ec) {
      // Closed by the peer, by a timeout or by us: stop writing too (the handlers still pending
      // complete with errors and release the session).
      self->closed_ = true;
      self->drop_queue();
      if (!self->writing_) self->write_timer_.cancel();
      return;
    }
    // Clients have nothing to say on this stream yet; their messages are read and ignored.
    self->in_.consume(self->in_.size());
    self->read_loop();
  });
}

}  // namespace easel::server
