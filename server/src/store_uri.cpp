// Store URIs: which backend, where, and how to name it without its password; the factory; the
// names of the requests one node makes of another's job.

#include <libpq-fe.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "easel/core/query.hpp"
#include "easel/server/job_store.hpp"
#include "postgres_job_store.hpp"
#include "sqlite_job_store.hpp"

namespace easel::server {
namespace {

constexpr std::string_view kForms = "a file path, sqlite:PATH or postgresql://…";

// "postgresql" for "postgresql://…"; empty when `uri` does not start with an RFC 3986 scheme
// followed by "://" (then it is a path, which may well contain a ':').
std::string scheme_of(std::string_view uri) {
  const auto end = uri.find("://");
  if (end == std::string_view::npos || end == 0) return {};
  const auto scheme = uri.substr(0, end);
  const auto letter = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); };
  if (!letter(scheme.front())) return {};
  for (const char c : scheme) {
    if (!letter(c) && !(c >= '0' && c <= '9') && c != '+' && c != '-' && c != '.') return {};
  }
  return std::string(scheme);
}

struct Secrets {
  std::string redacted;              // the URI with "***" for each password
  std::vector<std::string> written;  // each password as written, and percent-decoded
};

void add_secret(Secrets& s, std::string_view raw) {
  if (raw.empty()) return;
  s.written.emplace_back(raw);
  try {
    s.written.push_back(core::percent_decode(raw));
  } catch (const core::QueryError&) {  // badly encoded: the raw form is all there is
  }
}

// libpq URIs: scheme://[user[:password]@]host[:port][,host…][/dbname][?key=value&…].
Secrets find_secrets(std::string_view uri) {
  Secrets s{std::string(uri), {}};
  if (scheme_of(uri).empty()) return s;
  std::string& out = s.redacted;
  const auto begin = out.find("://") + 3;
  const auto end = std::min(out.find_first_of("/?", begin), out.size());
  const auto at = out.rfind('@', end == 0 ? 0 : end - 1);
  if (at != std::string::npos && at >= begin) {
    const auto colon = out.find(':', begin);
    if (colon < at) {
      add_secret(s, std::string_view(out).substr(colon + 1, at - colon - 1));
      out.replace(colon + 1, at - colon - 1, "***");
    }
  }
  const auto [before, query] = core::split_query(out);
  if (query.empty()) return s;
  std::string rebuilt;
  try {
    for (const auto& item : core::parse_query(query)) {
      if (!rebuilt.empty()) rebuilt += '&';
      const auto eq = item.raw.find('=');
      if (item.key == "password" && eq != std::string::npos) {
        add_secret(s, std::string_view(item.raw).substr(eq + 1));
        rebuilt += item.raw.substr(0, eq + 1) + "***";
      } else {
        rebuilt += item.raw;
      }
    }
  } catch (const core::QueryError&) {  // unreadable: none of it is shown
    add_secret(s, query);
    rebuilt = "***";
  }
  out = std::string(before) + "?" + rebuilt;
  return s;
}

// libpq's parse errors quote the part they could not read, which may be the password.
std::string scrubbed(std::string message, const Secrets& s) {
  for (const auto& secret : s.written) {
    for (auto at = message.find(secret); at != std::string::npos; at = message.find(secret, at + 3))
      message.replace(at, secret.size(), "***");
  }
  while (!message.empty() && (message.back() == '\n' || message.back() == ' '))
    message.pop_back();
  return message;
}

StoreLocation postgres_location(std::string_view uri) {
  const Secrets secrets = find_secrets(uri);
  char* error = nullptr;
  PQconninfoOption* options = PQconninfoParse(std::string(uri).c_str(), &error);
  if (options == nullptr) {
    const std::string why = error != nullptr ? scrubbed(error, secrets) : "out of memory";
    PQfreemem(error);
    throw StoreError("store URI '" + secrets.redacted + "': " + why);
  }
  PQconninfoFree(options);
  StoreLocation where;
  where.kind = StoreLocation::Kind::postgresql;
  where.conninfo = std::string(uri);
  where.display = secrets.redacted;
  return where;
}

StoreLocation sqlite_location(std::filesystem::path file) {
  StoreLocation where;
  where.kind = StoreLocation::Kind::sqlite;
  where.display = file.string();
  where.file = std::move(file);
  return where;
}

}  // namespace

std::string redact_store_uri(std::string_view uri) {
  return find_secrets(uri).redacted;
}

StoreLocation parse_store_uri(std::string_view uri, const std::filesystem::path& data_dir) {
  if (uri.empty()) return sqlite_location(data_dir / "easel.db");
  if (uri.starts_with("sqlite:")) {
    const auto file = uri.substr(7);
    if (file.empty()) throw StoreError("store URI 'sqlite:': no file named after 'sqlite:'");
    return sqlite_location(std::filesystem::path(file));
  }
  const std::string scheme = scheme_of(uri);
  if (scheme == "postgresql" || scheme == "postgres") return postgres_location(uri);
  if (!scheme.empty()) {
    throw StoreError("store URI '" + redact_store_uri(uri) + "': unknown scheme '" + scheme +
                     "' (" + std::string(kForms) + ")");
  }
  return sqlite_location(std::filesystem::path(uri));
}

std::unique_ptr<JobStore> open_job_store(const StoreLocation& where) {
  try {
    if (where.kind == StoreLocation::Kind::postgresql)
      return std::make_unique<PostgresJobStore>(where.conninfo, where.display);
    return std::make_unique<SqliteJobStore>(where.file);
  } catch (const StoreError&) {
    throw;
  } catch (const std::exception& e) {
    throw StoreError("job store " + where.display + ": " + e.what());
  }
}

const char* to_string(JobRequest r) {
  switch (r) {
    case JobRequest::cancel:
      return "cancel";
    case JobRequest::pause:
      return "pause";
    case JobRequest::resume:
      return "resume";
  }
  return "cancel";
}

JobRequest job_request_from_string(std::string_view s) {
  if (s == "cancel") return JobRequest::cancel;
  if (s == "pause") return JobRequest::pause;
  if (s == "resume") return JobRequest::resume;
  throw std::invalid_argument("unknown job request '" + std::string(s) + "'");
}

}  // namespace easel::server
