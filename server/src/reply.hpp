#pragma once
// What a route answers, independent of Beast's message types so routes can be tested as functions.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "easel/core/query.hpp"
#include "easel/protocol/problem.hpp"

namespace easel::server {

struct Reply {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
  std::optional<std::filesystem::path> file;  ///< sent as the body instead of `body`
  bool close = false;                         ///< close the connection after this reply
  bool head_only = false;  ///< HEAD: the GET's headers, Content-Length included, and no body
};

// Answers echo request bytes (paths, query keys); nlohmann's dump() throws on invalid UTF-8, which
// escaped from every route and from HttpSession's own 500 handler (found by fuzz/http_fuzz.cpp:
// one byte 0x80 in a query key). Invalid sequences are replaced by U+FFFD instead.
inline std::string dump_json(const nlohmann::json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

inline Reply json_reply(int status, const nlohmann::json& j) {
  Reply r;
  r.status = status;
  r.body = dump_json(j);
  return r;
}

inline Reply problem_reply(protocol::Problem p, const std::string& instance) {
  p.instance = instance;
  Reply r;
  r.status = p.status;
  r.content_type = protocol::kProblemMediaType;
  r.body = dump_json(nlohmann::json(p));
  return r;
}

inline Reply problem_reply(int status, const std::string& slug, const std::string& title,
                           const std::string& detail, const std::string& instance) {
  return problem_reply(protocol::make_problem(status, slug, title, detail), instance);
}

inline Reply not_found(const std::string& instance,
                       const std::string& detail = "no such resource") {
  return problem_reply(404, "not-found", "Not found", detail, instance);
}

/// Reads `query` into `out` (key → value, core::parse_query_map); on a malformed query returns the
/// 400 problem that says why, for the route to answer.
inline std::optional<Reply> read_query(std::string_view query, const std::string& instance,
                                       std::map<std::string, std::string>& out) {
  try {
    out = core::parse_query_map(query);
  } catch (const core::QueryError& e) {
    return problem_reply(400, "bad-query", "Bad query string", e.what(), instance);
  }
  return std::nullopt;
}

/// 405 with the Allow header (`allow`: e.g. "GET, POST").
inline Reply method_not_allowed(const std::string& instance, const std::string& allow) {
  Reply r = problem_reply(405, "method-not-allowed", "Method not allowed",
                          "this resource supports " + allow, instance);
  r.headers.emplace_back("Allow", allow);
  return r;
}

}  // namespace easel::server
