#pragma once
// A PostgreSQL server of a test's own: initdb in a scratch folder, `postgres` on a free loopback
// TCP port with password authentication (user "easel", a random password), stopped with an
// immediate shutdown (SIGQUIT, what `pg_ctl stop -m immediate` sends) and its folder removed when
// the object goes. Run as root, the server runs as the `postgres` user (PostgreSQL refuses root);
// it gets a parent-death signal, so a test that crashes does not leave it running.
//
//   EASEL_REQUIRE_POSTGRES(pg);                  // skips the test when PostgreSQL is not installed
//   const std::string uri = pg->create_database();   // postgresql://easel:…@127.0.0.1:PORT/db_1
//
// The binaries are found with `pg_config --bindir`, else in the newest /usr/lib/postgresql/*/bin
// (Debian's postgresql package, scripts/install-deps).

#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

namespace easel::testing {

class PostgresServer {
 public:
  /// Where initdb and postgres are, or nullopt with the reason in `why_not`.
  [[nodiscard]] static std::optional<std::filesystem::path> find_binaries(std::string& why_not);

  /// Starts a server from the binaries in `bin`. Throws std::runtime_error with the server's log
  /// when it does not come up within 30 s.
  explicit PostgresServer(const std::filesystem::path& bin);
  ~PostgresServer();
  PostgresServer(const PostgresServer&) = delete;
  PostgresServer& operator=(const PostgresServer&) = delete;

  /// One server for the whole test process, started on first use; nullptr (and the reason in
  /// `why_not`) when PostgreSQL is not installed or cannot run here. Throws when it is installed
  /// but does not start.
  [[nodiscard]] static PostgresServer* shared(std::string& why_not);

  [[nodiscard]] std::uint16_t port() const { return port_; }
  [[nodiscard]] const std::string& user() const { return user_; }
  [[nodiscard]] const std::string& password() const { return password_; }
  /// postgresql://easel:PASSWORD@127.0.0.1:PORT/`database`
  [[nodiscard]] std::string uri(const std::string& database = "postgres") const;
  /// A new, empty database (db_1, db_2, …) and its URI.
  [[nodiscard]] std::string create_database();
  /// Runs one SQL statement as the superuser in `database` and returns the first column of the
  /// first row ("" when there is none). Throws std::runtime_error with the server's message.
  std::string query(const std::string& database, const std::string& sql);

 private:
  void start_postmaster();
  void stop();

  std::filesystem::path bin_;
  std::filesystem::path dir_;  // the scratch folder: data/, the log, the socket
  std::string user_ = "easel";
  std::string password_;
  std::uint16_t port_ = 0;
  pid_t pid_ = -1;
  std::mutex mutex_;
  int databases_ = 0;
};

}  // namespace easel::testing

/// Declares `PostgresServer* var`, the process's shared server, or skips the test with the reason
/// when PostgreSQL is not installed.
#define EASEL_REQUIRE_POSTGRES(var)                                  \
  std::string var##_why_not;                                         \
  ::easel::testing::PostgresServer* const var =                      \
      ::easel::testing::PostgresServer::shared(var##_why_not);       \
  if (var == nullptr) {                                              \
    GTEST_SKIP() << "PostgreSQL is not available (" << var##_why_not \
                 << "); scripts/install-deps installs it";           \
  }
