#include "protocol_traffic.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>

#include "test_client.hpp"

namespace easel::server::testing {
namespace {

bool is_text(const std::string& content_type) {
  return content_type.find("json") != std::string::npos || content_type.rfind("text/", 0) == 0;
}

class TrafficLog {
 public:
  static TrafficLog& instance() {
    static TrafficLog log;
    return log;
  }

  [[nodiscard]] bool enabled() const { return !command_.empty(); }
  [[nodiscard]] const std::string& command() const { return command_; }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

  void append(const nlohmann::json& record) {
    if (!enabled()) {
      return;
    }
    const std::lock_guard lock(mutex_);
    // Flushed per record: the checker reads the file while this process still runs.
    out_ << record.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << '\n'
         << std::flush;
  }

 private:
  TrafficLog() {
    const char* command = std::getenv("EASEL_PROTOCOL_CHECK");
    if (command == nullptr || *command == '\0') {
      return;
    }
    command_ = command;
    path_ = std::filesystem::temp_directory_path() /
            ("easel-traffic-" + std::to_string(::getpid()) + ".jsonl");
    out_.open(path_, std::ios::trunc);
  }

  std::string command_;
  std::filesystem::path path_;
  std::ofstream out_;  // open for the whole process: a stream of thousands of frames is recorded
  std::mutex mutex_;
};

// Runs the checker over this process's traffic once every test has run.
class TrafficCheck : public ::testing::Environment {
 public:
  void TearDown() override {
    auto& log = TrafficLog::instance();
    std::error_code ec;
    if (!log.enabled() || std::filesystem::file_size(log.path(), ec) == 0 || ec) {
      std::filesystem::remove(log.path(), ec);  // nothing recorded: nothing to check
      return;
    }
    const std::string command = log.command() + " '" + log.path().string() + "' 2>&1";
    std::string output;
    FILE* pipe = ::popen(command.c_str(), "r");
    ASSERT_NE(pipe, nullptr) << "could not run " << command;
    std::array<char, 4096> buf{};
    while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe) != nullptr) {
      output += buf.data();
    }
    const int status = ::pclose(pipe);
    EXPECT_EQ(status, 0)
        << "responses or events disagree with protocol/openapi.yaml (traffic kept in " << log.path()
        << "):\n"
        << output;
    if (status == 0) {
      std::filesystem::remove(log.path());
    }
  }
};

// GoogleTest's registration idiom: before main, and gtest owns the environment.
// NOLINTNEXTLINE(cert-err58-cpp)
[[maybe_unused]] ::testing::Environment* const kTrafficCheck =
    ::testing::AddGlobalTestEnvironment(new TrafficCheck);

}  // namespace

void record_http(const std::string& method, const std::string& target, const HttpResult& result) {
  auto& log = TrafficLog::instance();
  if (!log.enabled()) {
    return;
  }
  const std::string type = result.header("content-type");
  nlohmann::json record = {{"kind", "http"},
                           {"method", method},
                           {"target", target},
                           {"status", result.status},
                           {"content_type", type}};
  if (is_text(type)) {
    record["body"] = result.body;
  } else {
    record["body_bytes"] = result.body.size();
  }
  log.append(record);
}

void record_ws(const std::string& target, const WsMessage& message) {
  auto& log = TrafficLog::instance();
  if (!log.enabled()) {
    return;
  }
  nlohmann::json record = {{"kind", "ws"}, {"target", target}};
  if (message.binary) {
    record["binary_bytes"] = message.data.size();
    record["png"] = message.data.rfind("\x89PNG\r\n\x1a\n", 0) == 0;
  } else {
    record["text"] = message.data;
  }
  log.append(record);
}

}  // namespace easel::server::testing
