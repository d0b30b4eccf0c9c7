// Whole HTTP requests, bytes to answers: the input is what a client writes on a connection. It is
// read through an in-memory beast::test::stream with the same parsers, limits and checks as
// HttpSession (header first with the header limit, framing checks, the route's body limit, then
// the body), then routed by the real Router over a real JobManager / SQLite store in a scratch data
// directory. Several pipelined requests per input are handled until the connection would close.
// WebSocket upgrades go through upgrade_target and, when accepted, subscribe to the event hub with
// their ?since= (the events resume request).
//
// HttpSession itself is bound to a TCP socket; this target repeats its sequence of steps rather
// than templating the session on its stream type (left for the server's owners, see
// docs/reliability.md). The first input byte picks the read size (1..32 bytes per read, or
// unlimited) so partial reads are exercised too.
#include <unistd.h>

#include <algorithm>
#include <boost/beast/_experimental/test/stream.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/string.hpp>
#include <boost/beast/http/empty_body.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/http/read.hpp>
#include <boost/beast/http/string_body.hpp>
#include <boost/beast/http/write.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>

#include "easel/server/job_store.hpp"
#include "easel/server/options.hpp"
#include "event_hub.hpp"
#include "job_manager.hpp"
#include "metrics.hpp"
#include "request_checks.hpp"
#include "router.hpp"

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using namespace easel::server;

namespace {

class NullSink final : public EventSink {
 public:
  void deliver(FramePtr) override {}
  void go_away() override {}
};

// One server's state for the whole fuzzing process, in a data directory removed at exit.
struct World {
  static std::filesystem::path make_dir() {
    auto dir =
        std::filesystem::temp_directory_path() / ("easel-http-fuzz-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir / "jobs");
    return dir;
  }
  static ServerOptions make_options() {
    ServerOptions o;
    o.data_dir = make_dir();
    o.token = "fuzz-token";
    // Small enough that the queue fills after a few accepted uploads and the disk stays bounded;
    // later valid submissions still run every check and are answered 429.
    o.jobs.queue_capacity = 4;
    o.http.upload_body_bytes = 1 << 20;
    o.http.small_body_bytes = 4 << 10;
    o.http.header_bytes = 4 << 10;
    return o;
  }

  World()
      : options(make_options()),
        store(open_job_store(parse_store_uri("", options.data_dir))),
        hub(store->max_seq(), 64),
        jobs(options, *store, hub, metrics),
        router(options, jobs, metrics) {
    // A few retained events so ?since= has something to replay or resync from.
    for (int i = 0; i < 80; ++i) {
      (void)hub.publish("0123456789abcdef0123456789abcdef",
                        easel::protocol::LogEventData{"info", "event " + std::to_string(i)});
    }
  }
  ~World() {
    std::error_code ec;
    std::filesystem::remove_all(options.data_dir, ec);
  }

  ServerOptions options;
  Metrics metrics;
  std::unique_ptr<JobStore> store;
  EventHub hub;
  JobManager jobs;  // never started: submissions are validated and queued, none runs
  Router router;
};

World& world() {
  static World w;
  return w;
}

// Serialises an answer as HttpSession would send it (the file body of an artifact is not read).
void serialise(const Reply& reply, unsigned version, bool keep_alive) {
  http::response<http::string_body> res(static_cast<http::status>(reply.status), version,
                                        reply.body);
  res.set(http::field::content_type, reply.content_type);
  for (const auto& [name, value] : reply.headers)
    res.set(name, value);
  res.keep_alive(keep_alive);
  res.prepare_payload();
  std::ostringstream out;
  out << res;
}

// Handles one request from the stream; false when the connection would be closed.
bool one_request(beast::test::stream& stream, beast::flat_buffer& buffer) {
  const auto& o = world().options;
  http::request_parser<http::empty_body> header_parser;
  header_parser.header_limit(static_cast<std::uint32_t>(o.http.header_bytes));
  header_parser.body_limit(std::max(o.http.upload_body_bytes, o.http.small_body_bytes));
  beast::error_code ec;
  http::read_header(stream, buffer, header_parser, ec);
  if (ec) return false;  // 400 / 413 / 431 or end of input: the session closes

  const auto& header = header_parser.get();
  if (auto bad = check_framing(header)) {
    serialise(*bad, header.version(), false);
    return false;
  }
  if (beast::websocket::is_upgrade(header)) {
    auto target = world().router.upgrade_target(header);
    if (auto* refuse = std::get_if<Reply>(&target)) {
      serialise(*refuse, header.version(), false);
    } else {
      const auto& t = std::get<EventStreamTarget>(target);
      const auto sink = std::make_shared<NullSink>();
      (void)world().hub.subscribe(sink, t.job, t.since);
    }
    return false;  // the connection now belongs to the WebSocket (or is closed)
  }
  const std::size_t limit =
      body_limit_for(header, o.http.upload_body_bytes, o.http.small_body_bytes);
  if (const auto length = header_parser.content_length(); length && *length > limit) return false;

  http::request_parser<http::string_body> body_parser(std::move(header_parser));
  body_parser.body_limit(limit);
  http::read(stream, buffer, body_parser, ec);
  if (ec) return false;
  const Request req = body_parser.release();
  Reply reply;
  try {
    reply = world().router.handle(req);
  } catch (const std::exception&) {
    // HttpSession answers 500 here; for a fuzzer an escaping exception is a bug in a route.
    __builtin_trap();
  }
  if (reply.status >= 500 && reply.status != 503) __builtin_trap();
  serialise(reply, req.version(), req.keep_alive());
  return req.keep_alive() && !reply.close;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t read_size = data[0] % 33;  // 0: no limit
  const beast::string_view bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  net::io_context ioc;
  beast::test::stream stream(ioc, bytes);
  if (read_size != 0) stream.read_size(read_size);
  stream.close_remote();  // the client sends these bytes, then half-closes
  beast::flat_buffer buffer;
  for (int i = 0; i < 8 && one_request(stream, buffer); ++i) {
  }
  return 0;
}
