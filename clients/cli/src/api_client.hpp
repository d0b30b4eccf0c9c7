#pragma once
// A small blocking client of the Easel HTTP + WebSocket API for the `easel submit / watch / get /
// cancel / pause / resume` commands (Beast's synchronous client side; one request per call).

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace easel::cli {

/// Where the server is and how to authenticate.
struct ServerAddress {
  std::string host = "127.0.0.1";
  std::uint16_t port = 8080;
  std::string token;  ///< sent as "Authorization: Bearer <token>" when not empty
};

/// Parses "http://host[:port][/]"; throws std::invalid_argument naming --server otherwise.
[[nodiscard]] ServerAddress parse_server_url(const std::string& url);

/// The server answered with an error; `what()` is the problem+json detail (or the body).
class ApiError : public std::runtime_error {
 public:
  ApiError(int status, const std::string& message) : std::runtime_error(message), status_(status) {}
  [[nodiscard]] int status() const { return status_; }

 private:
  int status_;
};

struct ApiResponse {
  int status = 0;
  std::map<std::string, std::string> headers;  ///< lower-case names
  std::string body;
};

/// One part of a multipart/form-data body.
struct FormPart {
  std::string name;
  std::string content;
  std::string filename;      ///< empty: a plain field
  std::string content_type;  ///< empty: none
};

class ApiClient {
 public:
  explicit ApiClient(ServerAddress address) : address_(std::move(address)) {}

  /// Sends one request. Throws ApiError for a 4xx/5xx answer (with the problem's title, detail
  /// and field errors), std::runtime_error when the server cannot be reached.
  ApiResponse request(const std::string& method, const std::string& target,
                      const std::string& body = "", const std::string& content_type = "",
                      const std::map<std::string, std::string>& headers = {}) const;
  nlohmann::json get_json(const std::string& target) const;
  nlohmann::json post_form(const std::string& target, const std::vector<FormPart>& parts,
                           const std::map<std::string, std::string>& headers = {}) const;

  /// Follows a WebSocket event stream; `on_event` gets each text frame's JSON and returns false to
  /// stop. Binary frames (snapshot PNGs) are skipped.
  template <class OnEvent>
  void follow_events(const std::string& target, OnEvent on_event) const {
    follow_events_impl(target, [&](const nlohmann::json& e) { return on_event(e); });
  }

  [[nodiscard]] const ServerAddress& address() const { return address_; }

 private:
  void follow_events_impl(const std::string& target,
                          const std::function<bool(const nlohmann::json&)>& on_event) const;
  ServerAddress address_;
};

/// Reads a whole file; throws std::invalid_argument naming `what` when it cannot.
[[nodiscard]] std::string read_input_file(const std::string& path, const std::string& what);

/// Options every client command has: --server (default $EASEL_SERVER or
/// http://127.0.0.1:8080) and --token (default $EASEL_TOKEN).
struct ClientArgs {
  std::string server;
  std::string token;
  [[nodiscard]] ApiClient client() const;
};

/// Adds --server and --token to a command.
void add_client_options(CLI::App& cmd, ClientArgs& args);

/// Follows job `id` (GET it, then its event stream from seq 0) with a progress bar on stderr
/// until it finishes. Returns the exit code of the job's outcome: 0 succeeded, 1 failed,
/// 3 cancelled or interrupted. Defined in cmd_watch.cpp.
int watch_job(const ApiClient& client, const std::string& id);

/// Runs `body`, printing an ApiError or any other error as one "easel: ..." line. Returns body's
/// exit code, 2 on an error.
int run_client_command(const std::function<int()>& body);

}  // namespace easel::cli
