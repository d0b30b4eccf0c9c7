#pragma once
// A libpq connection and its results, owned (RAII), with errors that name the store (without its
// password) and carry the server's SQLSTATE. Not thread-safe: the store serialises its use.

#include <libpq-fe.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "easel/server/job_store.hpp"

namespace easel::server::pg {

/// A statement the server refused; sqlstate() is its five-character code ("23505": a unique
/// violation), empty when the connection itself failed.
class QueryError : public StoreError {
 public:
  QueryError(const std::string& message, std::string sqlstate)
      : StoreError(message), sqlstate_(std::move(sqlstate)) {}
  [[nodiscard]] const std::string& sqlstate() const { return sqlstate_; }

 private:
  std::string sqlstate_;
};

class Result {
 public:
  explicit Result(PGresult* r) : r_(r, &PQclear) {}
  [[nodiscard]] int rows() const { return PQntuples(r_.get()); }
  [[nodiscard]] bool null(int row, int col) const { return PQgetisnull(r_.get(), row, col) != 0; }
  [[nodiscard]] std::string text(int row, int col) const;
  /// A column holding an integer (bigint, int, count(*)). Throws StoreError for anything else.
  [[nodiscard]] std::int64_t integer(int row, int col) const;
  /// Rows an INSERT, UPDATE or DELETE changed.
  [[nodiscard]] long affected() const;

 private:
  std::unique_ptr<PGresult, void (*)(PGresult*)> r_;
};

/// A text parameter of a statement; nullopt is SQL NULL.
using Param = std::optional<std::string>;

class Connection {
 public:
  /// Connects to `conninfo` (a libpq URI, parsed by libpq itself), waiting at most 5 s unless it
  /// sets connect_timeout. Throws StoreError naming `display` with libpq's reason.
  Connection(const std::string& conninfo, std::string display);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  /// One statement with $1… parameters, as one round trip. Reconnects first when the connection
  /// was lost (a restarted server). Throws QueryError with the server's message.
  Result exec(const char* sql, std::initializer_list<Param> params = {});
  /// Several statements without parameters (a migration's script).
  void exec_script(const char* sql);

  /// Waits until the server sends a notification on a channel this connection LISTENs to, or
  /// until `timeout`; true when one came (all that came are consumed), or when the connection was
  /// lost (the caller's next statement reconnects, and must not trust notifications alone).
  bool wait_for_notification(std::chrono::milliseconds timeout);

  [[nodiscard]] const std::string& display() const { return display_; }

  /// Runs after a lost connection was made again, before the statement that found it lost:
  /// what a session held (an advisory lock) is gone and may need taking again.
  std::function<void()> on_reconnect;

 private:
  void reconnect_if_lost();
  Result check(PGresult* r) const;

  PGconn* conn_ = nullptr;
  std::string display_;
  bool reconnect_pending_ = false;  // made again, on_reconnect not yet done
};

/// A transaction on `c`: BEGIN now, ROLLBACK when destroyed without commit().
class Transaction {
 public:
  explicit Transaction(Connection& c);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  Connection& c_;
  bool open_ = true;
};

}  // namespace easel::server::pg
