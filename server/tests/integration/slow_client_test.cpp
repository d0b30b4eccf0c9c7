// A WebSocket client that connects and never reads, over real TCP: the server's memory for it
// stays bounded (its event queue is capped), it is closed (queue limit → 1008, or the per-write
// deadline), and a client that reads normally on the same job sees every event.

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <regex>
#include <thread>

#include "server_fixture.hpp"

namespace easel::server::testing {
namespace {

namespace beast = boost::beast;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using namespace std::chrono_literals;

// Handshakes, then never reads. A 4 KiB receive buffer so the server's writes back up quickly.
class StalledClient {
 public:
  StalledClient(std::uint16_t port, const std::string& target) : ws_(ioc_) {
    auto& socket = beast::get_lowest_layer(ws_).socket();
    socket.open(tcp::v4());
    socket.set_option(net::socket_base::receive_buffer_size(4096));
    beast::get_lowest_layer(ws_).expires_after(10s);
    beast::get_lowest_layer(ws_).connect({net::ip::make_address("127.0.0.1"), port});
    ws_.handshake("127.0.0.1:" + std::to_string(port), target);
    beast::get_lowest_layer(ws_).expires_never();
  }
  /// Reads (finally) until the stream ends; true when it ended within `timeout` — by a close
  /// frame (its code in close_code) or by the socket being cut.
  bool ends_within(std::chrono::seconds timeout) {
    beast::get_lowest_layer(ws_).expires_after(timeout);
    beast::flat_buffer buffer;
    while (true) {
      beast::error_code ec;
      ws_.read(buffer, ec);
      buffer.clear();
      if (ec == beast::websocket::error::closed) {
        close_code = ws_.reason().code;
        close_reason = std::string(ws_.reason().reason.c_str());
        return true;
      }
      if (ec == beast::error::timeout) return false;
      if (ec) return true;
    }
  }
  int close_code = 0;
  std::string close_reason;

 private:
  net::io_context ioc_;
  beast::websocket::stream<beast::tcp_stream> ws_;
};

long metric(std::uint16_t port, const std::string& name) {
  const auto body = http_request(port, "GET", "/metrics").body;
  const std::regex line("\n" + name + " ([0-9-]+)\n");
  std::smatch m;
  return std::regex_search(body, m, line) ? std::stol(m[1]) : -1;
}

// Polls /metrics until `name` reads `value` (or 10 s); returns the last reading.
long metric_becomes(std::uint16_t port, const std::string& name, long value) {
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  long v = metric(port, name);
  while (v != value && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
    v = metric(port, name);
  }
  return v;
}

class SlowClientTest : public ServerTest {
 protected:
  // The job waits at the gate before its flood, so both clients attach before it starts.
  std::string submit_held_flood(ServerOptions o) {
    o.stages = noisy_stages(control_);
    control_->gate_open = false;
    start(o);
    const auto sub = submit_job(port_);
    EXPECT_EQ(sub.status, 202) << sub.body;
    return sub.json().at("id");
  }
  // Follows the job to its end on its own thread, counting progress events.
  std::thread follow(const std::string& id, int& progress_events) {
    auto ws = std::make_shared<WsClient>(port_, "/v1/jobs/" + id + "/events?since=0");
    return std::thread([ws, &progress_events] {
      std::vector<WsMessage> seen;
      try {
        (void)ws->read_until(
            [](const nlohmann::json& e) {
              return e.at("type") == "job" && e.at("state") == "succeeded";
            },
            seen, 60s);
      } catch (const std::exception&) {
        progress_events = -1;  // the reader was cut or timed out
        return;
      }
      for (const auto& m : seen)
        progress_events += !m.binary && m.json().at("type") == "progress" ? 1 : 0;
    });
  }
};

TEST_F(SlowClientTest, AQueueOverflowClosesTheStalledClientWith1008) {
  auto o = options();
  constexpr long kLimit = 256 * 1024;
  o.websocket.max_queued_bytes = kLimit;
  o.websocket.write_timeout = 30s;  // so the queue limit, not the deadline, is what acts
  const std::string id = submit_held_flood(o);
  StalledClient stalled(port_, "/v1/jobs/" + id + "/events?since=0");
  int progress_events = 0;
  auto reader = follow(id, progress_events);
  control_->gate_open = true;

  // 4,000 events of ~1.2 KB: ~5 MB, far more than the socket buffers plus the queue limit.
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  long peak = 0;
  while (metric(port_, "easel_websocket_slow_clients_closed_total") < 1 &&
         std::chrono::steady_clock::now() < deadline) {
    peak = std::max(peak, metric(port_, "easel_websocket_queued_bytes"));
    std::this_thread::sleep_for(10ms);
  }
  // Bounded: never more than the two clients' queue limits waiting, whatever the flood.
  EXPECT_LE(peak, 2 * kLimit);
  EXPECT_EQ(metric(port_, "easel_websocket_slow_clients_closed_total"), 1);
  reader.join();
  EXPECT_EQ(progress_events, 4000);  // the reader lost nothing and was not held up

  ASSERT_TRUE(stalled.ends_within(20s));
  EXPECT_EQ(stalled.close_code, 1008);
  EXPECT_NE(stalled.close_reason.find("reconnect with since="), std::string::npos)
      << stalled.close_reason;
  EXPECT_EQ(metric_becomes(port_, "easel_websocket_queued_bytes", 0), 0);
}

TEST_F(SlowClientTest, AWriteThatMissesItsDeadlineCutsTheStalledClient) {
  auto o = options();
  o.websocket.max_queued_bytes = 64ULL << 20;  // so the deadline, not the queue, is what acts
  o.websocket.write_timeout = 1s;
  const std::string id = submit_held_flood(o);
  StalledClient stalled(port_, "/v1/jobs/" + id + "/events?since=0");
  int progress_events = 0;
  auto reader = follow(id, progress_events);
  control_->gate_open = true;

  EXPECT_EQ(metric_becomes(port_, "easel_websocket_slow_clients_closed_total", 1), 1);
  reader.join();
  EXPECT_EQ(progress_events, 4000);
  ASSERT_TRUE(stalled.ends_within(20s));  // cut: no close frame, the socket just ends
  EXPECT_NE(stalled.close_code, 1008);
  // Its queue and session were released with it, although this side still holds its socket
  // (the reader has finished and left).
  EXPECT_EQ(metric_becomes(port_, "easel_websocket_queued_bytes", 0), 0);
  EXPECT_EQ(metric_becomes(port_, "easel_websocket_clients", 0), 0);
}

}  // namespace
}  // namespace easel::server::testing
