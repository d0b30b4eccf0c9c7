#include "test_client.hpp"

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <thread>

#include "protocol_traffic.hpp"

namespace easel::server::testing {
namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {
tcp::endpoint loopback(std::uint16_t port) {
  return {net::ip::make_address("127.0.0.1"), port};
}
}  // namespace

HttpResult http_request(std::uint16_t port, const std::string& method, const std::string& target,
                        const std::string& body,
                        const std::map<std::string, std::string>& headers) {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.expires_after(std::chrono::seconds(15));
  stream.connect(loopback(port));
  http::request<http::string_body> req(http::string_to_verb(method), target, 11);
  req.set(http::field::host, "127.0.0.1:" + std::to_string(port));
  for (const auto& [k, v] : headers)
    req.set(k, v);
  req.body() = body;
  if (!body.empty() || method == "POST") req.prepare_payload();
  http::write(stream, req);
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(64ULL << 20);
  http::read(stream, buffer, parser);
  HttpResult r;
  r.status = static_cast<int>(parser.get().result_int());
  for (const auto& f : parser.get()) {
    std::string name(f.name_string());
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    r.headers[name] = std::string(f.value());
  }
  r.body = parser.get().body();
  beast::error_code ec;
  stream.socket().shutdown(tcp::socket::shutdown_both, ec);
  record_http(method, target, r);
  return r;
}

std::string raw_exchange(std::uint16_t port, const std::string& bytes) {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.expires_after(std::chrono::seconds(5));
  stream.connect(loopback(port));
  net::write(stream, net::buffer(bytes));
  std::string out;
  char buf[4096];
  while (true) {
    beast::error_code ec;
    const std::size_t n = stream.read_some(net::buffer(buf), ec);
    out.append(buf, n);
    if (ec) break;
  }
  return out;
}

int raw_status(const std::string& answer) {
  if (answer.rfind("HTTP/1.", 0) != 0 || answer.size() < 12) return 0;
  return std::stoi(answer.substr(9, 3));
}

std::pair<std::string, std::string> multipart(const std::vector<FormField>& fields,
                                              const std::string& boundary) {
  std::string body;
  for (const auto& f : fields) {
    body += "--" + boundary + "\r\nContent-Disposition: form-data; name=\"" + f.name + "\"";
    if (!f.filename.empty()) body += "; filename=\"" + f.filename + "\"";
    body += "\r\n";
    if (!f.content_type.empty()) body += "Content-Type: " + f.content_type + "\r\n";
    body += "\r\n" + f.content + "\r\n";
  }
  body += "--" + boundary + "--\r\n";
  return {"multipart/form-data; boundary=" + boundary, body};
}

std::string synthetic_png(int width, int height, int seed) {
  cv::Mat img(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<unsigned char>(x * 255 / width),
                                          static_cast<unsigned char>(y * 255 / height),
                                          static_cast<unsigned char>((seed * 37) % 256));
    }
  }
  cv::circle(img, {width / 2 + seed % 5, height / 2}, std::min(width, height) / 4,
             cv::Scalar(20, 40, 220), cv::FILLED);
  std::vector<unsigned char> buf;
  cv::imencode(".png", img, buf);
  return {buf.begin(), buf.end()};
}

HttpResult submit_job(std::uint16_t port, const std::string& params,
                      const std::map<std::string, std::string>& headers) {
  std::vector<FormField> fields = {
      {"left", synthetic_png(64, 48, 1), "image/png", "left.png"},
      {"right", synthetic_png(64, 48, 2), "image/png", "right.png"},
  };
  if (!params.empty()) fields.push_back({"params", params, "application/json", ""});
  auto [type, body] = multipart(fields);
  auto h = headers;
  h["Content-Type"] = type;
  return http_request(port, "POST", "/v1/jobs", body, h);
}

struct WsClient::Impl {
  net::io_context ioc;
  beast::websocket::stream<beast::tcp_stream> ws{ioc};
  beast::flat_buffer buffer;
  std::string target;
};

WsClient::WsClient(std::uint16_t port, const std::string& target)
    : impl_(std::make_unique<Impl>()) {
  auto& lowest = beast::get_lowest_layer(impl_->ws);
  lowest.expires_after(std::chrono::seconds(10));
  lowest.connect(loopback(port));
  impl_->ws.handshake("127.0.0.1:" + std::to_string(port), target);
  impl_->target = target;
}

WsClient::~WsClient() {
  beast::error_code ec;
  beast::get_lowest_layer(impl_->ws).socket().close(ec);
}

WsMessage WsClient::read(std::chrono::milliseconds timeout) {
  // The tcp_stream timeout applies to the websocket read underneath.
  beast::get_lowest_layer(impl_->ws).expires_after(timeout);
  impl_->buffer.clear();
  impl_->ws.read(impl_->buffer);
  WsMessage m;
  m.binary = impl_->ws.got_binary();
  m.data = beast::buffers_to_string(impl_->buffer.data());
  record_ws(impl_->target, m);
  return m;
}

nlohmann::json wait_for_state(std::uint16_t port, const std::string& id, const std::string& state,
                              std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  nlohmann::json job;
  while (std::chrono::steady_clock::now() < deadline) {
    job = http_request(port, "GET", "/v1/jobs/" + id).json();
    const std::string s = job.value("state", "");
    if (s == state || s == "succeeded" || s == "failed" || s == "cancelled" || s == "interrupted") {
      return job;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return job;
}

}  // namespace easel::server::testing
