#pragma once
// A small blocking client for the integration tests: well-formed requests through Beast, raw bytes
// for the malformed ones, and a WebSocket reader. Loopback only.

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace easel::server::testing {

struct HttpResult {
  int status = 0;
  std::map<std::string, std::string> headers;  ///< lower-case names
  std::string body;
  [[nodiscard]] nlohmann::json json() const { return nlohmann::json::parse(body); }
  [[nodiscard]] std::string header(const std::string& lower_name) const {
    const auto it = headers.find(lower_name);
    return it == headers.end() ? std::string() : it->second;
  }
};

HttpResult http_request(std::uint16_t port, const std::string& method, const std::string& target,
                        const std::string& body = "",
                        const std::map<std::string, std::string>& headers = {});

/// Sends `bytes` as they are and returns everything the server answers until it closes (or 5 s).
std::string raw_exchange(std::uint16_t port, const std::string& bytes);
/// The status code of the first response line of a raw answer, 0 when there is none.
int raw_status(const std::string& answer);

struct FormField {
  std::string name;
  std::string content;
  std::string content_type;  ///< empty: none
  std::string filename;      ///< empty: none
};
/// Returns {content_type, body}.
std::pair<std::string, std::string> multipart(const std::vector<FormField>& fields,
                                              const std::string& boundary = "easel-test-boundary");

/// A PNG of a synthetic scene (a gradient and a disc), deterministic for a given seed.
std::string synthetic_png(int width, int height, int seed);

HttpResult submit_job(std::uint16_t port, const std::string& params = "",
                      const std::map<std::string, std::string>& headers = {});

/// One WebSocket message.
struct WsMessage {
  bool binary = false;
  std::string data;
  [[nodiscard]] nlohmann::json json() const { return nlohmann::json::parse(data); }
};

class WsClient {
 public:
  WsClient(std::uint16_t port, const std::string& target);
  ~WsClient();
  WsClient(const WsClient&) = delete;
  WsClient& operator=(const WsClient&) = delete;
  /// Throws on timeout or when the server closed the stream.
  WsMessage read(std::chrono::milliseconds timeout = std::chrono::seconds(10));
  /// Reads until a text event satisfies `done` (returns it), collecting everything read in `seen`.
  template <class Pred>
  nlohmann::json read_until(Pred done, std::vector<WsMessage>& seen,
                            std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      seen.push_back(read(std::max(left, std::chrono::milliseconds(1))));
      if (!seen.back().binary) {
        auto j = seen.back().json();
        if (done(j)) return j;
      }
    }
  }

 private:
  struct Impl;
  // Owned, so a handshake the server refuses (the constructor throws) frees it too: with a raw
  // pointer it leaked (LeakSanitizer, bad_requests_test under the asan-ubsan preset).
  std::unique_ptr<Impl> impl_;
};

/// Polls GET /v1/jobs/{id} until `state` (or a terminal state) or the timeout; returns the last
/// job.
nlohmann::json wait_for_state(std::uint16_t port, const std::string& id, const std::string& state,
                              std::chrono::milliseconds timeout = std::chrono::seconds(20));

}  // namespace easel::server::testing
