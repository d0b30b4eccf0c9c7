#include "easel/protocol/job.hpp"

#include <array>
#include <stdexcept>

#include "json_integer.hpp"

namespace easel::protocol {
namespace {

constexpr std::array<std::pair<JobState, const char*>, 8> kStates{{
    {JobState::queued, "queued"},
    {JobState::running, "running"},
    {JobState::paused, "paused"},
    {JobState::succeeded, "succeeded"},
    {JobState::failed, "failed"},
    {JobState::cancelled, "cancelled"},
    {JobState::interrupted, "interrupted"},
    {JobState::awaiting_canvas, "awaiting-canvas"},
}};

}  // namespace

const char* to_string(JobState s) {
  for (const auto& [state, name] : kStates) {
    if (state == s) return name;
  }
  return "unknown";
}

JobState job_state_from_string(const std::string& s) {
  for (const auto& [state, name] : kStates) {
    if (s == name) return state;
  }
  throw std::invalid_argument("state: unknown job state '" + s + "'");
}

bool is_terminal(JobState s) {
  return s == JobState::succeeded || s == JobState::failed || s == JobState::cancelled ||
         s == JobState::interrupted;
}

void to_json(nlohmann::json& j, const Job& job) {
  const std::string self = "/v1/jobs/" + job.id;
  j = {
      {"id", job.id},
      {"state", to_string(job.state)},
      {"stage", job.stage},
      {"stage_index", job.stage_index},
      {"stage_count", job.stage_count},
      {"progress", job.progress},
      {"created", job.created},
      {"updated", job.updated},
      {"artifacts", job.artifacts},
      {"last_seq", job.last_seq},
      {"links",
       {{"self", self}, {"events", self + "/events"}, {"artifacts", self + "/artifacts/"}}},
  };
  if (job.eta_seconds) j["eta_seconds"] = *job.eta_seconds;
  if (!job.error.empty()) j["error"] = job.error;
  if (!job.alarm.empty()) j["alarm"] = job.alarm;
  if (!job.nothing_painted.empty()) j["nothing_painted"] = job.nothing_painted;
  if (!job.parent.empty()) j["parent"] = job.parent;
  if (!job.node.empty()) j["node"] = job.node;
  if (!job.requested_arm.empty()) j["requested_arm"] = job.requested_arm;
  if (!job.requested_node.empty()) j["requested_node"] = job.requested_node;
}

namespace {

// Absent = empty. Out of line: GCC's -Wnull-dereference sees a null in json::value's inlined
// string path when several of these are inlined into one function (a false positive).
[[gnu::noinline]] std::string optional_string(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  return it == j.end() ? std::string() : it->get<std::string>();
}

}  // namespace

void from_json(const nlohmann::json& j, Job& job) {
  job.id = j.at("id").get<std::string>();
  job.state = job_state_from_string(j.at("state").get<std::string>());
  job.stage = j.at("stage").get<std::string>();
  job.stage_index = detail::integer_field<int>(j, "stage_index");
  job.stage_count = detail::integer_field<int>(j, "stage_count");
  job.progress = j.at("progress").get<double>();
  job.created = j.at("created").get<std::string>();
  job.updated = j.at("updated").get<std::string>();
  job.artifacts = j.at("artifacts").get<std::vector<std::string>>();
  job.last_seq = detail::integer_field<std::uint64_t>(j, "last_seq");
  job.eta_seconds.reset();
  if (j.contains("eta_seconds")) job.eta_seconds = j.at("eta_seconds").get<double>();
  job.error = optional_string(j, "error");
  job.alarm = optional_string(j, "alarm");
  job.nothing_painted = optional_string(j, "nothing_painted");
  job.parent = optional_string(j, "parent");
  job.node = optional_string(j, "node");
  job.requested_arm = optional_string(j, "requested_arm");
  job.requested_node = optional_string(j, "requested_node");
}

void to_json(nlohmann::json& j, const JobList& list) {
  j = {{"jobs", list.jobs}};
}

void from_json(const nlohmann::json& j, JobList& list) {
  list.jobs = j.at("jobs").get<std::vector<Job>>();
}

}  // namespace easel::protocol
