#include "request_checks.hpp"

#include <gtest/gtest.h>

namespace easel::server {
namespace http = boost::beast::http;
namespace {

RequestHeader header(unsigned version, std::vector<std::pair<std::string, std::string>> fields) {
  RequestHeader h;
  h.method(http::verb::post);
  h.target("/v1/jobs");
  h.version(version);
  for (auto& [k, v] : fields)
    h.insert(k, v);
  return h;
}

TEST(Framing, AcceptsOrdinaryRequests) {
  EXPECT_FALSE(check_framing(header(11, {{"Host", "x"}, {"Content-Length", "3"}})));
  EXPECT_FALSE(check_framing(header(11, {{"Host", "x"}, {"Transfer-Encoding", "chunked"}})));
  EXPECT_FALSE(check_framing(header(11, {{"Host", "x"}, {"Transfer-Encoding", " Chunked "}})));
  EXPECT_FALSE(check_framing(header(10, {{"Content-Length", "3"}})));
}

TEST(Framing, RejectsSmugglingShapes) {
  const std::vector<std::vector<std::pair<std::string, std::string>>> bad11 = {
      {{"Host", "x"}, {"Transfer-Encoding", "chunked"}, {"Content-Length", "3"}},
      {{"Host", "x"}, {"Content-Length", "3"}, {"Transfer-Encoding", "chunked"}},
      {{"Host", "x"}, {"Transfer-Encoding", "gzip"}},
      {{"Host", "x"}, {"Transfer-Encoding", "gzip, chunked"}},
      {{"Host", "x"}, {"Transfer-Encoding", "chunked, gzip"}},
      {{"Host", "x"}, {"Transfer-Encoding", "chunked"}, {"Transfer-Encoding", "chunked"}},
      {{"Host", "x"}, {"Content-Length", "3"}, {"Content-Length", "3"}},
      {{"Content-Length", "3"}},
      {{"Host", "x"}, {"Host", "y"}},
  };
  for (const auto& fields : bad11) {
    const auto r = check_framing(header(11, fields));
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r->status, 400);
    EXPECT_TRUE(r->close);
    EXPECT_EQ(r->content_type, "application/problem+json");
  }
  EXPECT_TRUE(check_framing(header(10, {{"Transfer-Encoding", "chunked"}})));
}

TEST(Framing, PicksTheUploadLimitOnlyForJobSubmission) {
  EXPECT_EQ(body_limit_for(header(11, {}), 1000, 10), 1000U);
  auto h = header(11, {});
  h.target("/v1/jobs?x=1");
  EXPECT_EQ(body_limit_for(h, 1000, 10), 1000U);
  h.method(http::verb::get);
  EXPECT_EQ(body_limit_for(h, 1000, 10), 10U);
  h.method(http::verb::post);
  h.target("/v1/jobs/abc:cancel");
  EXPECT_EQ(body_limit_for(h, 1000, 10), 10U);
  h.target("/v1/jobs/abc/canvas");  // a canvas photo is an upload
  EXPECT_EQ(body_limit_for(h, 1000, 10), 1000U);
}

}  // namespace
}  // namespace easel::server
