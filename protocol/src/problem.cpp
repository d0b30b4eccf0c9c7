#include "easel/protocol/problem.hpp"

#include "json_integer.hpp"

namespace easel::protocol {

Problem make_problem(int status, const std::string& slug, const std::string& title,
                     const std::string& detail) {
  Problem p;
  p.type = "/problems/" + slug;
  p.title = title;
  p.status = status;
  p.detail = detail;
  return p;
}

void to_json(nlohmann::json& j, const FieldError& e) {
  j = {{"field", e.field}, {"reason", e.reason}};
}

void from_json(const nlohmann::json& j, FieldError& e) {
  e.field = j.at("field").get<std::string>();
  e.reason = j.at("reason").get<std::string>();
}

void to_json(nlohmann::json& j, const Problem& p) {
  j = {{"type", p.type}, {"title", p.title}, {"status", p.status}};
  if (!p.detail.empty()) j["detail"] = p.detail;
  if (!p.instance.empty()) j["instance"] = p.instance;
  if (!p.errors.empty()) j["errors"] = p.errors;
}

void from_json(const nlohmann::json& j, Problem& p) {
  p.type = j.value("type", std::string("about:blank"));
  p.title = j.at("title").get<std::string>();
  p.status = detail::integer_field<int>(j, "status");
  p.detail = j.value("detail", std::string());
  p.instance = j.value("instance", std::string());
  p.errors = j.value("errors", std::vector<FieldError>());
}

}  // namespace easel::protocol
