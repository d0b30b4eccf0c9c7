// Many kinds of bad request, each answered with the right 4xx and an RFC 9457 problem, and a server
// that keeps answering afterwards.

#include "server_fixture.hpp"

namespace easel::server::testing {
namespace {

struct BadCase {
  BadCase(std::string w, int s, std::string m = "GET", std::string t = "/", std::string b = "",
          std::map<std::string, std::string> h = {})
      : what(std::move(w)),
        status(s),
        method(std::move(m)),
        target(std::move(t)),
        body(std::move(b)),
        headers(std::move(h)) {}
  std::string what;
  int status;
  std::string method;
  std::string target;
  std::string body;
  std::map<std::string, std::string> headers;
};

std::string png_header_only(std::uint32_t w, std::uint32_t h) {
  std::string s("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR", 16);
  for (const auto v : {w, h}) {
    for (int i = 3; i >= 0; --i)
      s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
  }
  return s + std::string("\x08\x02\0\0\0\0\0\0\0", 9);
}

BadCase form(const std::string& what, int status, const std::vector<FormField>& fields,
             std::map<std::string, std::string> headers = {}) {
  auto [type, body] = multipart(fields);
  headers["Content-Type"] = type;
  return {what, status, "POST", "/v1/jobs", body, headers};
}

void expect_problem(const HttpResult& r, int status, const std::string& what) {
  EXPECT_EQ(r.status, status) << what << ": " << r.body;
  EXPECT_EQ(r.header("content-type"), "application/problem+json") << what;
  nlohmann::json j;
  ASSERT_NO_THROW(j = r.json()) << what << ": " << r.body;
  EXPECT_EQ(j.at("status"), status) << what;
  EXPECT_FALSE(j.at("title").get<std::string>().empty()) << what;
  EXPECT_TRUE(j.contains("type")) << what;
  if (status == 422) {
    // docs/server.md: an invalid field is named in errors[{field, reason}].
    ASSERT_TRUE(j.contains("errors") && j.at("errors").is_array() && !j.at("errors").empty())
        << what << ": " << r.body;
    for (const auto& e : j.at("errors")) {
      EXPECT_FALSE(e.at("field").get<std::string>().empty()) << what;
      EXPECT_FALSE(e.at("reason").get<std::string>().empty()) << what;
    }
  }
}

TEST_F(ServerTest, BadRequestsGetTheRightProblem) {
  auto o = options();
  o.http.upload_body_bytes = 1 << 20;
  start(o);
  const std::string id = submit_job(port_).json().at("id");
  ASSERT_EQ(wait_for_state(port_, id, "succeeded").at("state"), "succeeded");
  const std::string l = synthetic_png(64, 48, 1);
  const std::string r = synthetic_png(64, 48, 2);

  std::vector<BadCase> cases = {
      {"unknown path", 404, "GET", "/nope"},
      {"unknown /v1 path", 404, "GET", "/v1/nothing"},
      {"wrong method on jobs", 405, "PUT", "/v1/jobs"},
      {"wrong method on healthz", 405, "DELETE", "/healthz"},
      {"unknown job", 404, "GET", "/v1/jobs/0123456789abcdef0123456789abcdef"},
      {"malformed job id", 404, "GET", "/v1/jobs/..%2f..%2fetc"},
      {"traversal artifact name", 400, "GET", "/v1/jobs/" + id + "/artifacts/..%2Fmanifest.json"},
      {"hidden artifact name", 400, "GET", "/v1/jobs/" + id + "/artifacts/.manifest.json.tmp"},
      {"missing artifact", 404, "GET", "/v1/jobs/" + id + "/artifacts/nothing.png"},
      {"unknown action", 404, "POST", "/v1/jobs/" + id + ":explode"},
      {"cancel a finished job", 409, "POST", "/v1/jobs/" + id + ":cancel"},
      {"events without upgrade", 426, "GET", "/v1/jobs/" + id + "/events"},
      {"bad limit", 400, "GET", "/v1/jobs?limit=abc"},
      {"limit out of range", 400, "GET", "/v1/jobs?limit=0"},
      {"unknown state filter", 400, "GET", "/v1/jobs?state=sleeping"},
      {"unknown query parameter", 400, "GET", "/v1/jobs?colour=red"},
      {"json instead of multipart",
       415,
       "POST",
       "/v1/jobs",
       "{}",
       {{"Content-Type", "application/json"}}},
      {"multipart without boundary",
       400,
       "POST",
       "/v1/jobs",
       "x",
       {{"Content-Type", "multipart/form-data"}}},
      {"truncated multipart",
       400,
       "POST",
       "/v1/jobs",
       "--b\r\nContent-Disposition: form-data; name=\"left\"\r\n\r\nabc",
       {{"Content-Type", "multipart/form-data; boundary=b"}}},
      form("missing right", 422, {{"left", l, "image/png", "l.png"}}),
      form(
          "unknown field", 422,
          {{"left", l, "image/png", ""}, {"right", r, "image/png", ""}, {"colour", "red", "", ""}}),
      {"duplicate field",
       400,
       "POST",
       "/v1/jobs",
       "--b\r\nContent-Disposition: form-data; name=\"left\"\r\n\r\n1\r\n"
       "--b\r\nContent-Disposition: form-data; name=\"left\"\r\n\r\n2\r\n--b--\r\n",
       {{"Content-Type", "multipart/form-data; boundary=b"}}},
      form("left is not an image", 422,
           {{"left", "hello, world", "image/png", ""}, {"right", r, "image/png", ""}}),
      form("decompression bomb header", 422,
           {{"left", png_header_only(30000, 30000), "image/png", ""},
            {"right", r, "image/png", ""}}),
      form("sizes differ", 422,
           {{"left", l, "image/png", ""}, {"right", synthetic_png(32, 48, 2), "image/png", ""}}),
      form("background without its pair", 422,
           {{"left", l, "image/png", ""},
            {"right", r, "image/png", ""},
            {"background_left", l, "image/png", ""}}),
      form("params not JSON", 422,
           {{"left", l, "image/png", ""},
            {"right", r, "image/png", ""},
            {"params", "{oops", "", ""}}),
      form("params with a number beyond double", 422,
           {{"left", l, "image/png", ""},
            {"right", r, "image/png", ""},
            {"params", R"({"sketch": {"steps": 1e3000}})", "", ""}}),
      form(
          "params not an object", 422,
          {{"left", l, "image/png", ""}, {"right", r, "image/png", ""}, {"params", "[1]", "", ""}}),
      form("params name an unknown stage", 422,
           {{"left", l, "image/png", ""},
            {"right", r, "image/png", ""},
            {"params", R"({"teleport": {}})", "", ""}}),
      form("params with a wrong type", 422,
           {{"left", l, "image/png", ""},
            {"right", r, "image/png", ""},
            {"params", R"({"sketch": {"steps": "many"}})", "", ""}}),
      form("bad idempotency key", 400,
           {{"left", l, "image/png", ""}, {"right", r, "image/png", ""}},
           {{"Idempotency-Key", std::string("\"a\x01b\"", 5)}}),
      {"body too large",
       413,
       "POST",
       "/v1/jobs",
       std::string(2 << 20, 'x'),
       {{"Content-Type", "multipart/form-data; boundary=b"}}},
      {"body on a small route too large", 413, "POST", "/v1/jobs/" + id + ":cancel",
       std::string(100 * 1024, 'x')},
  };
  ASSERT_GE(cases.size(), 20U);
  for (const auto& c : cases) {
    HttpResult res;
    ASSERT_NO_THROW(res = http_request(port_, c.method, c.target, c.body, c.headers)) << c.what;
    expect_problem(res, c.status, c.what);
    if (c.status == 405) {
      EXPECT_FALSE(res.header("allow").empty()) << c.what;
    }
  }

  // Framing the parser must refuse before reading a body (request smuggling shapes) and headers
  // that are too large or malformed; answered on raw sockets.
  const std::vector<std::pair<std::string, std::pair<int, std::string>>> raw = {
      {"TE and CL",
       {400,
        "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n"
        "Content-Length: 5\r\n\r\n0\r\n\r\n"}},
      {"TE not chunked",
       {400, "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: gzip\r\n\r\n"}},
      {"TE list",
       {400, "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: gzip, chunked\r\n\r\n"}},
      {"TE on HTTP/1.0",
       {400, "POST /v1/jobs HTTP/1.0\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n"}},
      {"no Host on 1.1", {400, "GET /healthz HTTP/1.1\r\n\r\n"}},
      {"two Hosts", {400, "GET /healthz HTTP/1.1\r\nHost: a\r\nHost: b\r\n\r\n"}},
      {"garbage request line", {400, "HELLO\r\n\r\n"}},
      {"bad version", {400, "GET / HTTP/9.9\r\nHost: x\r\n\r\n"}},
      {"header too large",
       {431, std::string("GET /healthz HTTP/1.1\r\nHost: x\r\nX-Big: ")
                 .append(20000, 'a')
                 .append("\r\n\r\n")}},
      {"bad chunk size",
       {400,
        "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: multipart/form-data; "
        "boundary=b\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n"}},
      {"upgrade on a non-stream path",
       {400,
        "GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: Upgrade\r\nUpgrade: websocket\r\n"
        "Sec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n\r\n"}},
      {"upgrade with a foreign Origin",
       {403,
        "GET /v1/events HTTP/1.1\r\nHost: 127.0.0.1\r\nOrigin: http://evil.example\r\n"
        "Connection: Upgrade\r\nUpgrade: websocket\r\nSec-WebSocket-Version: 13\r\n"
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n\r\n"}},
  };
  for (const auto& [what, c] : raw) {
    const std::string answer = raw_exchange(port_, c.second);
    EXPECT_EQ(raw_status(answer), c.first) << what << ":\n" << answer.substr(0, 300);
    EXPECT_NE(answer.find("application/problem+json"), std::string::npos) << what;
  }

  // Still healthy, and the finished job is intact.
  EXPECT_EQ(http_request(port_, "GET", "/healthz").status, 200);
  EXPECT_EQ(http_request(port_, "GET", "/v1/jobs/" + id).json().at("state"), "succeeded");
  EXPECT_EQ(http_request(port_, "GET", "/v1/jobs").json().at("jobs").size(), 1U);
}

TEST_F(ServerTest, BearerTokenGuardsV1) {
  auto o = options();
  o.token = "s3cret";
  start(o);
  const auto none = http_request(port_, "GET", "/v1/jobs");
  expect_problem(none, 401, "no token");
  EXPECT_EQ(none.header("www-authenticate"), "Bearer realm=\"easel\"");
  expect_problem(http_request(port_, "GET", "/v1/jobs", "", {{"Authorization", "Bearer nope"}}),
                 401, "wrong token");
  EXPECT_EQ(http_request(port_, "GET", "/v1/jobs", "", {{"Authorization", "Bearer s3cret"}}).status,
            200);
  EXPECT_EQ(http_request(port_, "GET", "/healthz").status, 200);  // probes need no token
  EXPECT_NO_THROW(WsClient(port_, "/v1/events?access_token=s3cret"));
  EXPECT_THROW(WsClient(port_, "/v1/events"), std::exception);
}

}  // namespace
}  // namespace easel::server::testing
