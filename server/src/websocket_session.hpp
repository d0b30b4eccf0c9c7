#pragma once
// One WebSocket event stream. The hub delivers shared, immutable frames from any thread; they are
// posted onto this session's strand and queued: stage/progress/log/job events in a FIFO bounded by
// bytes (when it overflows the client is closed with 1008 and must resume with ?since=), snapshots
// in a single latest-wins slot, arm states in one latest-wins slot per job (written after the
// FIFO, so they never delay a stage or progress event). One write at a time, each with its own
// deadline (Beast 1.74 has none for writes).

#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/empty_body.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/websocket/stream.hpp>
#include <deque>
#include <memory>
#include <vector>

#include "context.hpp"

namespace easel::server {

class WebSocketSession final : public EventSink,
                               public Closable,
                               public std::enable_shared_from_this<WebSocketSession> {
 public:
  /// `slot`: the client's connection slot, taken over from the HTTP session that upgraded.
  WebSocketSession(boost::asio::ip::tcp::socket&& socket, ServerContext& ctx, ClientSlot slot,
                   EventStreamTarget target);
  ~WebSocketSession() override;
  void run(boost::beast::http::request<boost::beast::http::empty_body> req);

  void deliver(FramePtr frame) override;
  void go_away() override;
  void shut() override { go_away(); }

 private:
  void on_accept(boost::beast::error_code ec);
  void enqueue(FramePtr frame);
  void drop_queue();
  void write_next();
  void on_write(boost::beast::error_code ec, std::size_t bytes);
  void read_loop();
  void start_close(boost::beast::websocket::close_code code, const std::string& reason);

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  boost::asio::steady_timer write_timer_;
  boost::beast::flat_buffer in_;
  ServerContext& ctx_;
  ClientSlot slot_;  // held for the connection's lifetime
  EventStreamTarget target_;

  std::deque<FramePtr> events_;
  std::size_t queued_bytes_ = 0;
  FramePtr snapshot_;                 // pending, latest-wins
  std::vector<FramePtr> arm_states_;  // pending, latest-wins per job; sent in seq order
  FramePtr in_flight_;                // being written
  bool in_flight_binary_ = false;
  bool writing_ = false;
  bool accepted_ = false;
  bool closing_ = false;  // a close frame is wanted after the current write
  bool closed_ = false;   // nothing more may be written
  std::uint64_t write_generation_ = 0;
  boost::beast::websocket::close_reason close_reason_;
};

}  // namespace easel::server
