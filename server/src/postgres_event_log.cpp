#include "postgres_event_log.hpp"

#include <nlohmann/json.hpp>

#include "easel/server/job_store.hpp"

namespace easel::server {
namespace {

const char* kind_name(FrameKind k) {
  switch (k) {
    case FrameKind::snapshot:
      return "snapshot";
    case FrameKind::arm:
      return "arm";
    case FrameKind::event:
      break;
  }
  return "event";
}

FrameKind kind_of(const std::string& name) {
  if (name == "snapshot") return FrameKind::snapshot;
  if (name == "arm") return FrameKind::arm;
  return FrameKind::event;
}

// bytea's text form for a parameter and from a result (bytea_output = hex, the default since
// PostgreSQL 9.0; the column is read with encode(…, 'hex') so the setting does not matter).
std::string to_hex(const std::string& bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out = "\\x";
  out.reserve(2 + 2 * bytes.size());
  for (const unsigned char c : bytes) {
    out += kDigits[c >> 4];
    out += kDigits[c & 15];
  }
  return out;
}

int nibble(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  throw StoreError("event log: a snapshot's bytes are not hex");
}

std::string from_hex(const std::string& hex) {
  if (hex.size() % 2 != 0) throw StoreError("event log: a snapshot's bytes are not hex");
  std::string out(hex.size() / 2, '\0');
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = static_cast<char>(nibble(hex[2 * i]) << 4 | nibble(hex[2 * i + 1]));
  return out;
}

// The stored text has the number the event was given written into it (it was appended before
// the number existed).
std::vector<LoggedEvent> events_of(const pg::Result& r) {
  std::vector<LoggedEvent> out;
  out.reserve(static_cast<std::size_t>(r.rows()));
  for (int i = 0; i < r.rows(); ++i) {
    LoggedEvent e;
    e.seq = static_cast<std::uint64_t>(r.integer(i, 0));
    e.job = r.text(i, 1);
    e.kind = kind_of(r.text(i, 2));
    auto doc = nlohmann::json::parse(r.text(i, 3));
    doc["seq"] = e.seq;
    e.text = doc.dump();
    if (!r.null(i, 4)) e.png = from_hex(r.text(i, 4));
    out.push_back(std::move(e));
  }
  return out;
}

// Whole statements, not concatenations (GCC 12's -Warray-bounds misfires on those).
constexpr const char* kReadAfter =
    "SELECT seq, job, kind, doc, encode(png, 'hex') FROM events WHERE seq > $1 ORDER BY seq "
    "LIMIT $2";
constexpr const char* kReadNewest =
    "SELECT * FROM (SELECT seq, job, kind, doc, encode(png, 'hex') FROM events ORDER BY seq DESC "
    "LIMIT $1) newest ORDER BY seq";

}  // namespace

PostgresEventLog::PostgresEventLog(const std::string& conninfo, const std::string& display,
                                   std::string node)
    : writer_(conninfo, display), reader_(conninfo, display), node_(std::move(node)) {
  // A LISTEN is the session's: a reconnected session listens again before its next statement.
  reader_.on_reconnect = [this] { (void)reader_.exec("LISTEN easel_events"); };
  (void)reader_.exec("LISTEN easel_events");
}

std::uint64_t PostgresEventLog::append(const LoggedEvent& event) {
  const std::lock_guard lock(write_mutex_);
  const pg::Param png =
      event.kind == FrameKind::snapshot ? pg::Param(to_hex(event.png)) : pg::Param();
  const auto r =
      writer_.exec("SELECT easel_append_event($1, $2, $3, $4::bytea, $5)",
                   {event.job, std::string(kind_name(event.kind)), event.text, png, node_});
  return static_cast<std::uint64_t>(r.integer(0, 0));
}

std::vector<LoggedEvent> PostgresEventLog::read_after(std::uint64_t after, std::size_t limit) {
  const std::lock_guard lock(read_mutex_);
  return events_of(reader_.exec(kReadAfter, {std::to_string(after), std::to_string(limit)}));
}

std::vector<LoggedEvent> PostgresEventLog::read_newest(std::size_t limit) {
  const std::lock_guard lock(read_mutex_);
  return events_of(reader_.exec(kReadNewest, {std::to_string(limit)}));
}

bool PostgresEventLog::wait(std::chrono::milliseconds timeout) {
  const std::lock_guard lock(read_mutex_);
  return reader_.wait_for_notification(timeout);
}

void PostgresEventLog::prune(std::chrono::seconds age) {
  const std::lock_guard lock(write_mutex_);
  (void)writer_.exec("DELETE FROM events WHERE created < now() - $1::bigint * interval '1 second'",
                     {std::to_string(age.count())});
  (void)writer_.exec(
      "DELETE FROM events e WHERE e.kind <> 'event' AND EXISTS (SELECT 1 FROM events n WHERE "
      "n.kind = e.kind AND n.job = e.job AND n.seq > e.seq)");
}

std::unique_ptr<EventLog> open_event_log(const StoreLocation& store, const std::string& node) {
  if (store.kind != StoreLocation::Kind::postgresql) return nullptr;
  return std::make_unique<PostgresEventLog>(store.conninfo, store.display, node);
}

}  // namespace easel::server
