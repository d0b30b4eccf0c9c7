// Requests that once crashed the server or echoed themselves back, and a second server on one
// data directory: each refused at the door, with a short problem naming the field.

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <iterator>

#include "easel/core/folder_lock.hpp"
#include "easel/pipeline/job.hpp"
#include "server_fixture.hpp"

namespace easel::server::testing {
namespace {

std::string deep_arrays(std::size_t depth) {
  return std::string(depth, '[') + std::string(depth, ']');
}

HttpResult submit_params(std::uint16_t port, const std::string& params) {
  const std::string l = synthetic_png(64, 48, 1);
  const std::string r = synthetic_png(64, 48, 2);
  auto [type, body] = multipart({{"left", l, "image/png", ""},
                                 {"right", r, "image/png", ""},
                                 {"params", params, "application/json", ""}});
  return http_request(port, "POST", "/v1/jobs", body, {{"Content-Type", type}});
}

std::string detail_of(const HttpResult& r) {
  return r.json().value("detail", std::string());
}

TEST_F(ServerTest, ParamsNestedAHundredThousandLevelsAreRefusedAndTheServerKeepsServing) {
  start();
  // 120,000 levels in 240 KB, under the 256 KB params limit: this segfaulted the server when the
  // error message printed the value.
  const std::string deep = R"({"sketch": {"steps": )" + deep_arrays(120000) + "}}";
  ASSERT_LT(deep.size(), 256U * 1024);
  const HttpResult r = submit_params(port_, deep);
  EXPECT_EQ(r.status, 422) << r.body.substr(0, 300);
  EXPECT_EQ(r.header("content-type"), "application/problem+json");
  EXPECT_LT(r.body.size(), 2048U) << "the problem echoes the value";
  EXPECT_NE(detail_of(r).find("params"), std::string::npos) << r.body;
  EXPECT_NE(detail_of(r).find("nested deeper than"), std::string::npos) << r.body;
  EXPECT_EQ(http_request(port_, "GET", "/healthz").status, 200);
}

TEST_F(ServerTest, ARefusedParameterIsQuotedShortlyNotEchoedWhole) {
  auto o = options();
  o.stages = pipeline::default_stages;  // the real stages read their sections with ParamReader
  start(o);
  // A 100 KB string where a number belongs, and a 16-level array (within the nesting bound).
  const std::string long_string =
      R"({"trimap": {"erosions": ")" + std::string(100000, 'x') + "\"}}";
  const HttpResult a = submit_params(port_, long_string);
  EXPECT_EQ(a.status, 422);
  EXPECT_LT(a.body.size(), 2048U) << "the problem echoes the value";
  EXPECT_NE(detail_of(a).find("trimap.erosions"), std::string::npos) << a.body.substr(0, 300);
  const std::string nested = R"({"trimap": {"erosions": )" + deep_arrays(14) + "}}";
  const HttpResult b = submit_params(port_, nested);
  EXPECT_EQ(b.status, 422);
  EXPECT_NE(detail_of(b).find("an array of 1 value"), std::string::npos) << b.body;
}

TEST_F(ServerTest, ParamsWithADuplicateKeyAreRefused) {
  start();
  const HttpResult r = submit_params(port_, R"({"sketch": {"steps": 4, "steps": 5}})");
  EXPECT_EQ(r.status, 422) << r.body;
  EXPECT_NE(detail_of(r).find("\"steps\" appears twice"), std::string::npos) << r.body;
  const HttpResult twice = submit_params(port_, R"({"sketch": {}, "sketch": {}})");
  EXPECT_EQ(twice.status, 422) << twice.body;
}

TEST_F(ServerTest, ASecondServerOnTheSameDataDirectoryIsRefusedNamingTheFirst) {
  start();
  const std::string holder =
      "easel serve pid " + std::to_string(::getpid()) + " port " + std::to_string(port_);
  EXPECT_EQ(core::FolderLock::read_holder(options().data_dir / "easel.lock"), holder);
  try {
    Server second(options());
    FAIL() << "a second server started on the same data directory";
  } catch (const core::FolderBusy& e) {
    EXPECT_EQ(e.holder(), holder);
    EXPECT_NE(std::string(e.what()).find("in use by another process"), std::string::npos);
  }
  // The first one is untouched and serves on.
  const std::string id = submit_job(port_).json().at("id");
  EXPECT_EQ(wait_for_state(port_, id, "succeeded").at("state"), "succeeded");
  // Once it stops, the folder is free again.
  stop();
  EXPECT_NO_THROW(start());
}

HttpResult submit_from(std::uint16_t port, const std::map<std::string, std::string>& browser) {
  auto [type, body] = multipart({{"left", synthetic_png(64, 48, 1), "image/png", ""},
                                 {"right", synthetic_png(64, 48, 2), "image/png", ""}});
  auto headers = browser;
  headers["Content-Type"] = type;
  return http_request(port, "POST", "/v1/jobs", body, headers);
}

TEST_F(ServerTest, PagesOfOtherOriginsCannotSubmitOrCancelJobs) {
  auto o = options();
  o.allowed_origins = {"https://studio.example"};
  control_->gate_open = false;  // the job waits in its gated stage, so a cancel has work to do
  start(o);
  const std::string own = "http://127.0.0.1:" + std::to_string(port_);
  const std::string id = submit_job(port_).json().at("id");

  const std::vector<std::pair<std::string, std::map<std::string, std::string>>> refused = {
      {"a foreign Origin", {{"Origin", "http://evil.example"}}},
      {"the null Origin of a sandboxed page", {{"Origin", "null"}}},
      {"the right host on another port", {{"Origin", "http://127.0.0.1:1"}}},
      {"Sec-Fetch-Site cross-site without Origin", {{"Sec-Fetch-Site", "cross-site"}}},
      {"Sec-Fetch-Site same-site", {{"Origin", own}, {"Sec-Fetch-Site", "same-site"}}},
  };
  for (const auto& [what, headers] : refused) {
    const HttpResult submit = submit_from(port_, headers);
    EXPECT_EQ(submit.status, 403) << what << ": " << submit.body;
    EXPECT_EQ(submit.header("content-type"), "application/problem+json") << what;
    const HttpResult cancel =
        http_request(port_, "POST", "/v1/jobs/" + id + ":cancel", "", headers);
    EXPECT_EQ(cancel.status, 403) << what << ": " << cancel.body;
    // Reading is not changing state: GETs stay open to any page, as before.
    EXPECT_EQ(http_request(port_, "GET", "/v1/jobs/" + id, "", headers).status, 200) << what;
  }
  // Nothing was submitted or cancelled by the refused requests.
  EXPECT_EQ(http_request(port_, "GET", "/v1/jobs").json().at("jobs").size(), 1U);
  EXPECT_NE(http_request(port_, "GET", "/v1/jobs/" + id).json().at("state"), "cancelled");

  // The dashboard (its own origin), an allowed origin and scripts without browser headers pass.
  EXPECT_EQ(submit_from(port_, {{"Origin", own}, {"Sec-Fetch-Site", "same-origin"}}).status, 202);
  EXPECT_EQ(submit_from(port_, {{"Origin", "https://studio.example"}}).status, 202);
  EXPECT_EQ(submit_from(port_, {}).status, 202);
  // 202 while it runs, 200 when it was still queued (cancelled at once): accepted either way.
  EXPECT_THAT(
      http_request(port_, "POST", "/v1/jobs/" + id + ":cancel", "", {{"Origin", own}}).status,
      ::testing::AnyOf(200, 202));
  control_->gate_open = true;
}

std::string upgrade_request(const std::string& key) {
  return "GET /v1/events HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: Upgrade\r\n"
         "Upgrade: websocket\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Key: " +
         key + "\r\n\r\n";
}

TEST_F(ServerTest, AWebSocketKeyMustBeASixteenByteBase64Nonce) {
  start();
  for (const std::string bad : {"hello", "dGhlIHNhbXBsZSBub25jZQ", "dGhlIHNhbXBsZSBub25jZR==",
                                "dGhlIHNhbXBsZSBub25j!Q==", "dGhlIHNhbXBsZSBub25jZQ==AAAA"}) {
    const std::string answer = raw_exchange(port_, upgrade_request(bad));
    EXPECT_EQ(raw_status(answer), 400) << bad << ":\n" << answer.substr(0, 300);
  }
  // Valid keys (Beast's client makes random ones) upgrade in every WebSocket test of this suite.
}

std::string header_of(const std::string& answer, const std::string& name) {
  const std::string head = answer.substr(0, answer.find("\r\n\r\n"));
  std::string lower = head;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const auto at = lower.find("\r\n" + name + ":");
  if (at == std::string::npos) return {};
  const auto from = head.find_first_not_of(' ', at + 2 + name.size() + 1);
  return head.substr(from, head.find("\r\n", from) - from);
}

std::string raw_request(const std::string& method, const std::string& target,
                        const std::string& extra = "") {
  return method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n" + extra +
         "\r\n";
}

// RFC 9110 §9.3.2: HEAD is GET without the body — same status and headers, Content-Length of
// what GET would send. §9.3.7: OPTIONS says what a resource allows; a CORS preflight from an
// allowed origin gets its answer without credentials, other origins get none.
TEST_F(ServerTest, HeadAndOptionsAnswerOnEveryRoute) {
  auto o = options();
  o.allowed_origins = {"https://studio.example"};
  start(o);
  const std::string id = submit_job(port_).json().at("id");
  ASSERT_EQ(wait_for_state(port_, id, "succeeded").at("state"), "succeeded");
  for (const std::string& target :
       std::vector<std::string>{"/healthz", "/metrics", "/v1/jobs", "/v1/jobs/" + id, "/v1/robot",
                                "/v1/samples", "/", "/v1/jobs/" + id + "/artifacts/sketch.png"}) {
    const HttpResult get = http_request(port_, "GET", target);
    const std::string head = raw_exchange(port_, raw_request("HEAD", target));
    // /metrics counts the requests themselves: its length may grow by a digit between the GET and
    // the HEAD, so HEAD must match the GET before it or the one after it.
    const HttpResult get_after = http_request(port_, "GET", target);
    EXPECT_EQ(raw_status(head), get.status) << target << ":\n" << head.substr(0, 300);
    const std::string length = header_of(head, "content-length");
    EXPECT_TRUE(length == std::to_string(get.body.size()) ||
                length == std::to_string(get_after.body.size()))
        << target << ": HEAD says " << length << ", GET sent " << get.body.size() << " then "
        << get_after.body.size();
    EXPECT_EQ(header_of(head, "content-type"), get.header("content-type")) << target;
    EXPECT_EQ(head.substr(head.find("\r\n\r\n") + 4), "") << target << ": HEAD sent a body";

    const std::string options = raw_exchange(port_, raw_request("OPTIONS", target));
    EXPECT_EQ(raw_status(options), 204) << target << ":\n" << options.substr(0, 300);
    const std::string allow = header_of(options, "allow");
    for (const char* m : {"GET", "HEAD", "OPTIONS"})
      EXPECT_NE(allow.find(m), std::string::npos) << target << ": Allow " << allow;
    EXPECT_EQ(header_of(options, "access-control-allow-origin"), "") << target;
  }
  const std::string jobs_allow =
      header_of(raw_exchange(port_, raw_request("OPTIONS", "/v1/jobs")), "allow");
  EXPECT_NE(jobs_allow.find("POST"), std::string::npos) << jobs_allow;
  EXPECT_EQ(raw_status(raw_exchange(port_, raw_request("OPTIONS", "/v1/nothing"))), 404);

  const std::string preflight =
      "Origin: https://studio.example\r\n"
      "Access-Control-Request-Method: POST\r\n";
  const std::string allowed = raw_exchange(port_, raw_request("OPTIONS", "/v1/jobs", preflight));
  EXPECT_EQ(raw_status(allowed), 204) << allowed;
  EXPECT_EQ(header_of(allowed, "access-control-allow-origin"), "https://studio.example");
  EXPECT_NE(header_of(allowed, "access-control-allow-methods").find("POST"), std::string::npos);
  EXPECT_NE(header_of(allowed, "access-control-allow-headers").find("Idempotency-Key"),
            std::string::npos);
  const std::string foreign = raw_exchange(
      port_, raw_request("OPTIONS", "/v1/jobs",
                         "Origin: http://evil.example\r\nAccess-Control-Request-Method: POST\r\n"));
  EXPECT_EQ(header_of(foreign, "access-control-allow-origin"), "") << foreign;
  // The allowed origin's real request can read its answer.
  EXPECT_EQ(http_request(port_, "GET", "/v1/jobs", "", {{"Origin", "https://studio.example"}})
                .header("access-control-allow-origin"),
            "https://studio.example");
}

TEST_F(ServerTest, APreflightNeedsNoTokenButTheRequestItAnnouncesDoes) {
  auto o = options();
  o.token = "s3cret";
  o.allowed_origins = {"https://studio.example"};
  start(o);
  const std::string origin = "Origin: https://studio.example\r\n";
  EXPECT_EQ(raw_status(raw_exchange(port_, raw_request("OPTIONS", "/v1/jobs", origin))), 204);
  EXPECT_EQ(raw_status(raw_exchange(port_, raw_request("HEAD", "/v1/jobs", origin))), 401);
  EXPECT_EQ(raw_status(raw_exchange(
                port_, raw_request("HEAD", "/v1/jobs", "Authorization: Bearer s3cret\r\n"))),
            200);
}

TEST_F(ServerTest, TheBearerSchemeIsCaseInsensitive) {
  auto o = options();
  o.token = "s3cret";
  start(o);
  for (const std::string auth : {"Bearer s3cret", "bearer s3cret", "BEARER  s3cret"}) {
    EXPECT_EQ(http_request(port_, "GET", "/v1/jobs", "", {{"Authorization", auth}}).status, 200)
        << auth;
  }
  for (const std::string auth : {"Bearer s3cre", "Basic s3cret", "Bearers3cret", "Bearer "}) {
    EXPECT_EQ(http_request(port_, "GET", "/v1/jobs", "", {{"Authorization", auth}}).status, 401)
        << auth;
  }
}

TEST_F(ServerTest, ACalibrationTheRectifyStageCannotUseIsRefusedBeforeTheJobIsQueued) {
  start();
  const auto submit_with = [this](const std::string& calibration) {
    auto [type, body] = multipart({{"left", synthetic_png(64, 48, 1), "image/png", ""},
                                   {"right", synthetic_png(64, 48, 2), "image/png", ""},
                                   {"calibration", calibration, "", ""}});
    return http_request(port_, "POST", "/v1/jobs", body, {{"Content-Type", type}});
  };
  std::ifstream in(easel::testing::source_dir() / "assets/samples/vase/stereo.yml");
  const std::string sample_calibration((std::istreambuf_iterator<char>(in)),
                                       std::istreambuf_iterator<char>());
  ASSERT_FALSE(sample_calibration.empty());
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"YAML without the matrices", "%YAML:1.0\n---\nfoo: 1\n"},
      {"not YAML at all", "{{{{ [[[ :::"},
      {"a calibration of 640x480 for 64x48 images", sample_calibration},
  };
  for (const auto& [what, text] : cases) {
    const HttpResult r = submit_with(text);
    EXPECT_EQ(r.status, 422) << what << ": " << r.body;
    const std::string detail = detail_of(r);
    EXPECT_EQ(detail.rfind("calibration: ", 0), 0U) << what << ": " << detail;
    EXPECT_EQ(detail.find("OpenCV("), std::string::npos) << what << ": " << detail;
    EXPECT_EQ(detail.find(".cpp:"), std::string::npos) << what << ": " << detail;
  }
  EXPECT_EQ(http_request(port_, "GET", "/v1/jobs").json().at("jobs").size(), 0U);
}

}  // namespace
}  // namespace easel::server::testing
