#include "easel/server/multipart.hpp"

#include <gtest/gtest.h>

namespace easel::server {
namespace {

std::string part(const std::string& name, const std::string& body,
                 const std::string& extra_headers = "") {
  // Built by appending: GCC 12 at -O3 warns falsely (-Wrestrict) on chained concatenation.
  std::string s("--XyZ\r\nContent-Disposition: form-data; name=\"");
  s.append(name).append("\"\r\n").append(extra_headers).append("\r\n").append(body).append("\r\n");
  return s;
}

TEST(MultipartBoundary, AcceptsQuotedAndBareBoundaries) {
  EXPECT_EQ(multipart_boundary("multipart/form-data; boundary=XyZ"), "XyZ");
  EXPECT_EQ(multipart_boundary("Multipart/Form-Data; charset=utf-8; boundary=\"a b'c\""), "a b'c");
}

TEST(MultipartBoundary, RejectsEveryMalformedShape) {
  for (const char* ct :
       {"application/json", "multipart/form-data",
        "multipart/form-data; boundary=", "multipart/form-data; boundary=\"\"",
        "multipart/mixed; boundary=x", "multipart/form-data; boundary=\"unterminated",
        "multipart/form-data; boundary=a; boundary=b", "multipart/form-data boundary=x",
        "multipart/form-data; boundary=\"ends \""}) {
    EXPECT_THROW((void)multipart_boundary(ct), MultipartError) << ct;
  }
  EXPECT_THROW(
      (void)multipart_boundary(std::string("multipart/form-data; boundary=").append(71, 'a')),
      MultipartError);
  EXPECT_NO_THROW(
      (void)multipart_boundary(std::string("multipart/form-data; boundary=").append(70, 'a')));
}

TEST(Multipart, ParsesPartsWithFilenamesAndTypes) {
  const std::string body =
      "--XyZ\r\nContent-Disposition: form-data; name=\"left\"; filename=\"l.png\"\r\n"
      "Content-Type: IMAGE/PNG\r\n\r\n\x89PNG\r\n--Xy not a boundary\r\n"
      "--XyZ\r\nContent-Disposition: form-data; name=params\r\n\r\n{}\r\n--XyZ--\r\n";
  const auto parts = parse_multipart(body, "XyZ");
  ASSERT_EQ(parts.size(), 2U);
  EXPECT_EQ(parts[0].name, "left");
  EXPECT_EQ(parts[0].filename, "l.png");
  EXPECT_EQ(parts[0].content_type, "image/png");
  // A line that only starts like the boundary belongs to the body.
  EXPECT_EQ(parts[0].body, "\x89PNG\r\n--Xy not a boundary");
  EXPECT_EQ(parts[1].name, "params");
  EXPECT_EQ(parts[1].body, "{}");
  EXPECT_TRUE(parts[1].content_type.empty());
}

TEST(Multipart, EmptyBodyAndNoTrailingCrlfAreFine) {
  const auto parts = parse_multipart(part("a", "") + "--XyZ--", "XyZ");
  ASSERT_EQ(parts.size(), 1U);
  EXPECT_TRUE(parts[0].body.empty());
}

TEST(Multipart, RejectsMalformedBodies) {
  const std::string ok = part("a", "1");
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"empty body", ""},
      {"preamble", "junk\r\n" + ok + "--XyZ--"},
      {"no closing delimiter", ok},
      {"truncated inside a part", "--XyZ\r\nContent-Disposition: form-data; name=\"a\"\r\n\r\nabc"},
      {"truncated inside headers", "--XyZ\r\nContent-Disposition: form-da"},
      {"no parts", "--XyZ--"},
      {"epilogue", ok + "--XyZ--\r\nextra"},
      {"boundary followed by junk", "--XyZjunk\r\n"},
      {"duplicate name", ok + part("a", "2") + "--XyZ--"},
      {"missing disposition", "--XyZ\r\nContent-Type: text/plain\r\n\r\nx\r\n--XyZ--"},
      {"disposition not form-data",
       "--XyZ\r\nContent-Disposition: attachment; name=\"a\"\r\n\r\nx\r\n--XyZ--"},
      {"missing name", "--XyZ\r\nContent-Disposition: form-data\r\n\r\nx\r\n--XyZ--"},
      {"empty name", "--XyZ\r\nContent-Disposition: form-data; name=\"\"\r\n\r\nx\r\n--XyZ--"},
      {"duplicate name parameter",
       "--XyZ\r\nContent-Disposition: form-data; name=a; name=b\r\n\r\nx\r\n--XyZ--"},
      {"unterminated quote",
       "--XyZ\r\nContent-Disposition: form-data; name=\"a\r\n\r\nx\r\n--XyZ--"},
      {"filename*",
       "--XyZ\r\nContent-Disposition: form-data; name=a; filename*=utf-8''x\r\n\r\nx\r\n--XyZ--"},
      {"two dispositions",
       "--XyZ\r\nContent-Disposition: form-data; name=a\r\nContent-Disposition: "
       "form-data; name=b\r\n\r\nx\r\n--XyZ--"},
      {"bad content type", part("a", "x", "Content-Type: png\r\n") + "--XyZ--"},
      {"transfer encoding", part("a", "x", "Content-Transfer-Encoding: base64\r\n") + "--XyZ--"},
      {"folded header", part("a", "x", "X-A: 1\r\n  continued\r\n") + "--XyZ--"},
      {"header without colon", part("a", "x", "garbage\r\n") + "--XyZ--"},
      {"bare LF in headers",
       "--XyZ\r\nContent-Disposition: form-data; name=a\nX: y\r\n\r\nx\r\n--XyZ--"},
      {"LF-only line ends", "--XyZ\nContent-Disposition: form-data; name=a\n\nx\n--XyZ--"},
      {"header too long",
       part("a", "x", std::string("X-Pad: ").append(2000, 'p').append("\r\n")) + "--XyZ--"},
      {"name too long", part(std::string(65, 'n'), "x") + "--XyZ--"},
  };
  for (const auto& [what, body] : bad) {
    EXPECT_THROW((void)parse_multipart(body, "XyZ"), MultipartError) << what;
  }
}

TEST(Multipart, EnforcesThePartCount) {
  std::string body;
  // Names spelt out: "p" + std::to_string(i) here trips GCC 12's -O3 -Warray-bounds and
  // -Wstringop-overflow false positives (the PR 105651 family) once inlined.
  for (const char* name : {"p0", "p1", "p2", "p3", "p4", "p5", "p6", "p7", "p8"})
    body += part(name, "x");
  body += "--XyZ--";
  EXPECT_THROW((void)parse_multipart(body, "XyZ"), MultipartError);
  MultipartLimits generous;
  generous.max_parts = 9;
  EXPECT_EQ(parse_multipart(body, "XyZ", generous).size(), 9U);
}

// Cheap deterministic fuzzing: every prefix and many single-byte mutations of a valid body either
// parse or throw MultipartError — never crash, hang or read out of bounds (ASan build checks the
// latter).
TEST(Multipart, SurvivesTruncationAndMutation) {
  const std::string valid =
      part("left", "\x89PNG\r\n\x1a\n--XyZ-") + part("params", "{\"a\":1}") + "--XyZ--\r\n";
  for (std::size_t n = 0; n <= valid.size(); ++n) {
    try {
      (void)parse_multipart(std::string_view(valid).substr(0, n), "XyZ");
    } catch (const MultipartError&) {
    }
  }
  std::uint32_t state = 12345;
  int parsed = 0;
  for (int i = 0; i < 5000; ++i) {
    std::string m = valid;
    for (int k = 0; k < 3; ++k) {
      state = state * 1664525U + 1013904223U;
      m[(state >> 8) % m.size()] = static_cast<char>(state >> 24);
    }
    try {
      const auto parts = parse_multipart(m, "XyZ");
      ++parsed;
      for (const auto& p : parts) {
        EXPECT_GE(p.body.data(), m.data());
        EXPECT_LE(p.body.data() + p.body.size(), m.data() + m.size());
      }
    } catch (const MultipartError&) {
    }
  }
  EXPECT_GT(parsed, 0);  // mutations in part bodies are still valid bodies
}

}  // namespace
}  // namespace easel::server
