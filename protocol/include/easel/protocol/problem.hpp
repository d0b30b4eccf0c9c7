#pragma once
// RFC 9457 problem details (application/problem+json), the body of every error the server answers.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace easel::protocol {

inline constexpr const char* kProblemMediaType = "application/problem+json";

/// One offending field of a request, e.g. {"field": "left", "reason": "not a PNG or JPEG"}.
struct FieldError {
  std::string field;
  std::string reason;
};

struct Problem {
  std::string type = "about:blank";  ///< a URI reference, "/problems/<slug>" for Easel's own kinds
  std::string title;                 ///< short, the same for every occurrence of the type
  int status = 500;
  std::string detail;              ///< this occurrence, in a sentence
  std::string instance;            ///< the request target
  std::vector<FieldError> errors;  ///< extension member, omitted when empty
};

/// A problem of Easel's own kind `slug` (type "/problems/<slug>").
[[nodiscard]] Problem make_problem(int status, const std::string& slug, const std::string& title,
                                   const std::string& detail);

void to_json(nlohmann::json& j, const FieldError& e);
void from_json(const nlohmann::json& j, FieldError& e);
void to_json(nlohmann::json& j, const Problem& p);
/// Requires "status" and "title"; "type" defaults to about:blank as RFC 9457 says.
void from_json(const nlohmann::json& j, Problem& p);

}  // namespace easel::protocol
