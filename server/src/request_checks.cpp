#include "request_checks.hpp"

#include <algorithm>
#include <cctype>

namespace easel::server {
namespace http = boost::beast::http;

namespace {

std::string lower_trimmed(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t'))
    s.remove_suffix(1);
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

Reply bad_framing(const std::string& detail, const RequestHeader& h) {
  Reply r = problem_reply(400, "bad-framing", "Ambiguous request framing", detail,
                          std::string(h.target()));
  r.close = true;  // the rest of the stream cannot be trusted to be where we think it is
  return r;
}

}  // namespace

std::optional<Reply> check_framing(const RequestHeader& h) {
  const auto te_count = std::distance(h.equal_range(http::field::transfer_encoding).first,
                                      h.equal_range(http::field::transfer_encoding).second);
  const auto cl_count = std::distance(h.equal_range(http::field::content_length).first,
                                      h.equal_range(http::field::content_length).second);
  const auto host_count = std::distance(h.equal_range(http::field::host).first,
                                        h.equal_range(http::field::host).second);
  if (te_count > 1) return bad_framing("Transfer-Encoding is given more than once", h);
  if (cl_count > 1) return bad_framing("Content-Length is given more than once", h);
  if (te_count == 1) {
    if (h.version() < 11) return bad_framing("Transfer-Encoding is not allowed in HTTP/1.0", h);
    if (cl_count == 1) {
      return bad_framing("Transfer-Encoding and Content-Length must not be used together", h);
    }
    if (lower_trimmed(h[http::field::transfer_encoding]) != "chunked") {
      return bad_framing("Transfer-Encoding must be exactly 'chunked'", h);
    }
  }
  if (h.version() >= 11 && host_count != 1) {
    return bad_framing(
        host_count == 0 ? "HTTP/1.1 requires a Host header" : "Host is given more than once", h);
  }
  return std::nullopt;
}

namespace {
std::string_view path_of(const RequestHeader& h) {
  const std::string_view target = h.target();
  return target.substr(0, target.find('?'));
}
// Calibrations upload images too (chessboard pairs, a chart photo), and so does a canvas photo
// (POST /v1/jobs/{id}/canvas).
bool is_upload(std::string_view path) {
  return path == "/v1/jobs" || path.starts_with("/v1/calibrations/") ||
         (path.starts_with("/v1/jobs/") && path.ends_with("/canvas"));
}
}  // namespace

bool runs_long(const RequestHeader& h) {
  if (h.method() != http::verb::post) return false;
  const std::string_view path = path_of(h);
  return is_upload(path) || path == "/v1/captures";
}

std::size_t body_limit_for(const RequestHeader& h, std::size_t upload_limit,
                           std::size_t small_limit) {
  return h.method() == http::verb::post && is_upload(path_of(h)) ? upload_limit : small_limit;
}

}  // namespace easel::server
