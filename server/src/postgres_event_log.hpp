#pragma once
// The fleet's event log in PostgreSQL (event_log.hpp; the `events` table of pg_schema.cpp). One
// connection appends (any thread, under a mutex); another LISTENs and reads (the feed's thread).

#include <mutex>
#include <string>

#include "event_log.hpp"
#include "pg_connection.hpp"

namespace easel::server {

class PostgresEventLog final : public EventLog {
 public:
  /// Connects twice to `conninfo`, whose schema the job store has already migrated.
  PostgresEventLog(const std::string& conninfo, const std::string& display, std::string node);

  std::uint64_t append(const LoggedEvent& event) override;
  std::vector<LoggedEvent> read_after(std::uint64_t after, std::size_t limit) override;
  std::vector<LoggedEvent> read_newest(std::size_t limit) override;
  bool wait(std::chrono::milliseconds timeout) override;
  void prune(std::chrono::seconds age) override;

 private:
  std::mutex write_mutex_;
  pg::Connection writer_;
  std::mutex read_mutex_;
  pg::Connection reader_;
  std::string node_;
};

}  // namespace easel::server
