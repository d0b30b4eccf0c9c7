#include "pg_connection.hpp"

#include <poll.h>

#include <array>
#include <charconv>
#include <vector>

namespace easel::server::pg {
namespace {

// libpq's messages end with a newline and continue on tab-indented lines; one line reads better
// in a log and in an HTTP problem's detail.
std::string one_line(const char* message) {
  std::string out;
  for (const char* p = message; p != nullptr && *p != '\0'; ++p) {
    if (*p == '\n' || *p == '\t' || *p == '\r') {
      if (!out.empty() && out.back() != ' ') out += ' ';
    } else {
      out += *p;
    }
  }
  while (!out.empty() && out.back() == ' ')
    out.pop_back();
  return out.empty() ? std::string("no message from libpq") : out;
}

// The server's NOTICEs ("relation already exists, skipping") are not the user's business.
void ignore_notice(void* /*arg*/, const char* /*message*/) {}

}  // namespace

std::string Result::text(int row, int col) const {
  return {PQgetvalue(r_.get(), row, col),
          static_cast<std::size_t>(PQgetlength(r_.get(), row, col))};
}

std::int64_t Result::integer(int row, int col) const {
  const char* p = PQgetvalue(r_.get(), row, col);
  const auto length = static_cast<std::size_t>(PQgetlength(r_.get(), row, col));
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(p, p + length, value);
  if (ec != std::errc{} || end != p + length || length == 0) {
    throw StoreError("job store: column " + std::to_string(col) + " is not an integer: '" +
                     std::string(p, length) + "'");
  }
  return value;
}

long Result::affected() const {
  const char* n = PQcmdTuples(r_.get());
  return n == nullptr || *n == '\0' ? 0 : std::stol(n);
}

Connection::Connection(const std::string& conninfo, std::string display)
    : display_(std::move(display)) {
  // Ours come first: with expand_dbname, the URI's own settings (the dbname entry, expanded
  // last) override them. statement_timeout bounds a statement stuck behind a lock another
  // server holds; connect_timeout bounds an unreachable host.
  const std::array<const char*, 5> keys{"connect_timeout", "application_name", "options", "dbname",
                                        nullptr};
  const std::array<const char*, 5> values{"5", "easel", "-c statement_timeout=30000",
                                          conninfo.c_str(), nullptr};
  conn_ = PQconnectdbParams(keys.data(), values.data(), 1);
  if (conn_ == nullptr) throw StoreError("job store " + display_ + ": out of memory");
  if (PQstatus(conn_) != CONNECTION_OK) {
    const std::string reason = one_line(PQerrorMessage(conn_));
    PQfinish(conn_);
    conn_ = nullptr;
    throw StoreError("job store " + display_ + ": cannot connect: " + reason);
  }
  PQsetNoticeProcessor(conn_, ignore_notice, nullptr);
}

Connection::~Connection() {
  PQfinish(conn_);
}

void Connection::reconnect_if_lost() {
  if (PQstatus(conn_) == CONNECTION_OK && !reconnect_pending_) return;
  if (PQstatus(conn_) != CONNECTION_OK) {
    PQreset(conn_);
    if (PQstatus(conn_) != CONNECTION_OK) {
      throw QueryError("job store " + display_ + ": connection lost, reconnect failed: " +
                           one_line(PQerrorMessage(conn_)),
                       "");
    }
    PQsetNoticeProcessor(conn_, ignore_notice, nullptr);
    reconnect_pending_ = true;
  }
  // Until it has succeeded once, every statement tries it first: a session without what it
  // held must not carry on as if it had it. Its own statements run as any others.
  reconnect_pending_ = false;
  if (!on_reconnect) return;
  try {
    on_reconnect();
  } catch (...) {
    reconnect_pending_ = true;
    throw;
  }
}

Result Connection::check(PGresult* r) const {
  Result result(r);
  const ExecStatusType status = r == nullptr ? PGRES_FATAL_ERROR : PQresultStatus(r);
  if (status == PGRES_COMMAND_OK || status == PGRES_TUPLES_OK) return result;
  const char* state = r == nullptr ? nullptr : PQresultErrorField(r, PG_DIAG_SQLSTATE);
  const char* message = r == nullptr ? PQerrorMessage(conn_) : PQresultErrorMessage(r);
  throw QueryError("job store " + display_ + ": " + one_line(message),
                   state == nullptr ? "" : state);
}

Result Connection::exec(const char* sql, std::initializer_list<Param> params) {
  reconnect_if_lost();
  std::vector<const char*> values;
  values.reserve(params.size());
  for (const auto& p : params)
    values.push_back(p ? p->c_str() : nullptr);
  return check(PQexecParams(conn_, sql, static_cast<int>(values.size()), nullptr, values.data(),
                            nullptr, nullptr, 0));
}

void Connection::exec_script(const char* sql) {
  reconnect_if_lost();
  (void)check(PQexec(conn_, sql));
}

bool Connection::wait_for_notification(std::chrono::milliseconds timeout) {
  reconnect_if_lost();
  const auto drain = [this] {
    bool any = false;
    while (PGnotify* n = PQnotifies(conn_)) {
      PQfreemem(n);
      any = true;
    }
    return any;
  };
  if (PQconsumeInput(conn_) == 0) return true;
  if (drain()) return true;
  pollfd fd{PQsocket(conn_), POLLIN, 0};
  if (fd.fd < 0) return true;
  const int ready = ::poll(&fd, 1, static_cast<int>(timeout.count()));
  if (ready <= 0) return false;  // the timeout, or a signal: the caller looks again anyway
  if (PQconsumeInput(conn_) == 0) return true;
  return drain();
}

Transaction::Transaction(Connection& c) : c_(c) {
  (void)c_.exec("BEGIN");
}

Transaction::~Transaction() {
  if (!open_) return;
  try {
    (void)c_.exec("ROLLBACK");
  } catch (const std::exception&) {  // NOLINT(bugprone-empty-catch): a lost connection rolls back
  }
}

void Transaction::commit() {
  (void)c_.exec("COMMIT");
  open_ = false;
}

}  // namespace easel::server::pg
