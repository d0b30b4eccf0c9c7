#include "api_client.hpp"

#include <algorithm>
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <cctype>
#include <charconv>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>

namespace easel::cli {
namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

constexpr auto kTimeout = std::chrono::seconds(60);

std::string error_message(int status, const std::string& body) {
  try {
    const auto p = nlohmann::json::parse(body);
    std::string msg = p.value("title", "error") + " (" + std::to_string(status) + ")";
    if (p.contains("detail")) msg += ": " + p.at("detail").get<std::string>();
    // Which inputs were wrong, as the problem names them (its `errors`), so the user knows
    // which flag to change.
    std::string fields;
    for (const auto& e : p.value("errors", nlohmann::json::array())) {
      if (!e.is_object() || !e.contains("field") || !e.at("field").is_string()) continue;
      fields += (fields.empty() ? "" : ", ") + e.at("field").get<std::string>();
    }
    if (!fields.empty()) msg += " [field: " + fields + "]";
    return msg;
  } catch (const std::exception&) {
    return "HTTP " + std::to_string(status) + (body.empty() ? "" : ": " + body.substr(0, 200));
  }
}

std::string host_header(const ServerAddress& a) {
  return a.host + ":" + std::to_string(a.port);
}

std::string random_boundary() {
  std::random_device rd;
  std::string b = "easel-";
  static constexpr char kHex[] = "0123456789abcdef";
  for (int i = 0; i < 32; ++i)
    b.push_back(kHex[rd() & 0xF]);
  return b;
}

}  // namespace

ServerAddress parse_server_url(const std::string& url) {
  const std::string scheme = "http://";
  if (url.rfind(scheme, 0) != 0) {
    throw std::invalid_argument("--server: '" + url + "' must start with http://");
  }
  std::string rest = url.substr(scheme.size());
  if (const auto slash = rest.find('/'); slash != std::string::npos) {
    if (rest.substr(slash) != "/") {
      throw std::invalid_argument("--server: '" + url + "' must not have a path");
    }
    rest = rest.substr(0, slash);
  }
  ServerAddress a;
  const auto colon = rest.rfind(':');
  a.host = rest.substr(0, colon);
  if (colon != std::string::npos) {
    const std::string port = rest.substr(colon + 1);
    unsigned v = 0;
    const auto [p, ec] = std::from_chars(port.data(), port.data() + port.size(), v);
    if (port.empty() || ec != std::errc() || p != port.data() + port.size() || v == 0 ||
        v > 65535) {
      throw std::invalid_argument("--server: port '" + port + "' is not in [1, 65535]");
    }
    a.port = static_cast<std::uint16_t>(v);
  }
  if (a.host.empty()) throw std::invalid_argument("--server: '" + url + "' has no host");
  return a;
}

ApiResponse ApiClient::request(const std::string& method, const std::string& target,
                               const std::string& body, const std::string& content_type,
                               const std::map<std::string, std::string>& headers) const {
  net::io_context ioc;
  tcp::resolver resolver(ioc);
  beast::tcp_stream stream(ioc);
  stream.expires_after(kTimeout);
  beast::error_code ec;
  const auto endpoints = resolver.resolve(address_.host, std::to_string(address_.port), ec);
  if (!ec) stream.connect(endpoints, ec);
  if (ec) {
    throw std::runtime_error("cannot reach the server at http://" + host_header(address_) + ": " +
                             ec.message());
  }
  http::request<http::string_body> req(http::string_to_verb(method), target, 11);
  req.set(http::field::host, host_header(address_));
  req.set(http::field::user_agent, "easel-cli");
  if (!address_.token.empty()) req.set(http::field::authorization, "Bearer " + address_.token);
  if (!content_type.empty()) req.set(http::field::content_type, content_type);
  for (const auto& [k, v] : headers)
    req.set(k, v);
  req.body() = body;
  req.prepare_payload();
  http::write(stream, req);
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(1ULL << 30);
  http::read(stream, buffer, parser);
  ApiResponse r;
  r.status = static_cast<int>(parser.get().result_int());
  for (const auto& f : parser.get()) {
    std::string name(f.name_string());
    for (auto& c : name)
      c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    r.headers[name] = std::string(f.value());
  }
  r.body = std::move(parser.get().body());
  stream.socket().shutdown(tcp::socket::shutdown_both, ec);
  if (r.status >= 400) throw ApiError(r.status, error_message(r.status, r.body));
  return r;
}

nlohmann::json ApiClient::get_json(const std::string& target) const {
  return nlohmann::json::parse(request("GET", target).body);
}

nlohmann::json ApiClient::post_form(const std::string& target, const std::vector<FormPart>& parts,
                                    const std::map<std::string, std::string>& headers) const {
  std::string boundary;
  std::string body;
  do {  // a boundary that occurs in a part would end it early
    boundary = random_boundary();
  } while (std::any_of(parts.begin(), parts.end(), [&](const FormPart& p) {
    return p.content.find(boundary) != std::string::npos;
  }));
  for (const auto& p : parts) {
    body += "--" + boundary + "\r\nContent-Disposition: form-data; name=\"" + p.name + "\"";
    if (!p.filename.empty()) body += "; filename=\"" + p.filename + "\"";
    body += "\r\n";
    if (!p.content_type.empty()) body += "Content-Type: " + p.content_type + "\r\n";
    body += "\r\n" + p.content + "\r\n";
  }
  body += "--" + boundary + "--\r\n";
  return nlohmann::json::parse(
      request("POST", target, body, "multipart/form-data; boundary=" + boundary, headers).body);
}

void ApiClient::follow_events_impl(
    const std::string& target, const std::function<bool(const nlohmann::json&)>& on_event) const {
  net::io_context ioc;
  tcp::resolver resolver(ioc);
  beast::websocket::stream<beast::tcp_stream> ws(ioc);
  auto& lowest = beast::get_lowest_layer(ws);
  lowest.expires_after(kTimeout);
  beast::error_code ec;
  const auto endpoints = resolver.resolve(address_.host, std::to_string(address_.port), ec);
  if (!ec) lowest.connect(endpoints, ec);
  if (ec) {
    throw std::runtime_error("cannot reach the server at http://" + host_header(address_) + ": " +
                             ec.message());
  }
  const std::string token = address_.token;
  ws.set_option(
      beast::websocket::stream_base::decorator([token](beast::websocket::request_type& r) {
        r.set(http::field::user_agent, "easel-cli");
        if (!token.empty()) r.set(http::field::authorization, "Bearer " + token);
      }));
  beast::websocket::response_type res;
  ws.handshake(res, host_header(address_), target, ec);
  if (ec) {
    if (res.result_int() >= 400) {
      throw ApiError(static_cast<int>(res.result_int()),
                     error_message(static_cast<int>(res.result_int()), res.body()));
    }
    throw std::runtime_error("WebSocket " + target + ": " + ec.message());
  }
  // The server pings an idle stream; the WebSocket layer answers. No read deadline of our own:
  // a job may be paused for a long time.
  lowest.expires_never();
  beast::flat_buffer buffer;
  while (true) {
    buffer.clear();
    ws.read(buffer, ec);
    if (ec == beast::websocket::error::closed) {
      throw std::runtime_error("the server closed the event stream: " +
                               std::string(ws.reason().reason.c_str()));
    }
    if (ec) throw std::runtime_error("event stream: " + ec.message());
    if (ws.got_binary()) continue;
    if (!on_event(nlohmann::json::parse(beast::buffers_to_string(buffer.data())))) break;
  }
  ws.close(beast::websocket::close_code::normal, ec);
}

std::string read_input_file(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(what + ": cannot read '" + path + "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

ApiClient ClientArgs::client() const {
  std::string url = server;
  if (url.empty()) {
    const char* env = std::getenv("EASEL_SERVER");
    url = env != nullptr && *env != '\0' ? env : "http://127.0.0.1:8080";
  }
  ServerAddress a = parse_server_url(url);
  a.token = token;
  if (a.token.empty()) {
    if (const char* env = std::getenv("EASEL_TOKEN"); env != nullptr) a.token = env;
  }
  return ApiClient(a);
}

void add_client_options(CLI::App& cmd, ClientArgs& args) {
  cmd.add_option("--server", args.server,
                 "Server URL, http://host:port (default $EASEL_SERVER or http://127.0.0.1:8080)");
  cmd.add_option("--token", args.token, "Bearer token (default $EASEL_TOKEN)");
}

int run_client_command(const std::function<int()>& body) {
  try {
    return body();
  } catch (const ApiError& e) {
    std::cerr << "easel: " << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "easel: " << e.what() << "\n";
  }
  return 2;
}

}  // namespace easel::cli
