// Expect: 100-continue is answered only after the header passed its checks.

#include "server_fixture.hpp"

namespace easel::server::testing {
namespace {
TEST_F(ServerTest, ExpectContinueIsAnsweredAfterTheHeaderChecks) {
  auto o = options();
  o.http.upload_body_bytes = 1 << 20;
  start(o);
  auto [type, body] = multipart({{"left", synthetic_png(64, 48, 1), "image/png", ""},
                                 {"right", synthetic_png(64, 48, 2), "image/png", ""}});
  std::string head = "POST /v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n";
  head += "Content-Type: " + type + "\r\nExpect: 100-continue\r\n";
  const std::string ok = raw_exchange(
      port_, head + "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body);
  EXPECT_EQ(raw_status(ok), 100) << ok.substr(0, 200);
  EXPECT_NE(ok.find("HTTP/1.1 202 Accepted"), std::string::npos) << ok.substr(0, 400);
  // Too large: refused at once, no 100, so the client never sends the bytes.
  const std::string big = raw_exchange(port_, head + "Content-Length: 5000000\r\n\r\n");
  EXPECT_EQ(raw_status(big), 413) << big.substr(0, 200);
  EXPECT_EQ(big.find("100 Continue"), std::string::npos);
}

}  // namespace
}  // namespace easel::server::testing
