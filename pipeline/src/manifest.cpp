#include "easel/pipeline/manifest.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <utility>

#include "easel/core/json_fields.hpp"
#include "easel/core/json_reader.hpp"
#include "easel/pipeline/job_directory.hpp"

namespace easel::pipeline {
namespace {

constexpr std::array<std::pair<StageState, std::string_view>, 6> kStageStates{{
    {StageState::pending, "pending"},
    {StageState::running, "running"},
    {StageState::succeeded, "succeeded"},
    {StageState::skipped, "skipped"},
    {StageState::failed, "failed"},
    {StageState::cancelled, "cancelled"},
}};
constexpr std::array<std::pair<ManifestState, std::string_view>, 4> kManifestStates{{
    {ManifestState::running, "running"},
    {ManifestState::succeeded, "succeeded"},
    {ManifestState::failed, "failed"},
    {ManifestState::cancelled, "cancelled"},
}};

template <typename E, std::size_t N>
E state_from(const std::array<std::pair<E, std::string_view>, N>& table, const nlohmann::json& j,
             std::string_view key, const std::string& where) {
  const std::string text = core::field<std::string>(j, key, where);
  for (const auto& [value, name] : table) {
    if (name == text) {
      return value;
    }
  }
  std::string known;
  for (const auto& entry : table) {
    known += (known.empty() ? "" : ", ") + std::string(entry.second);
  }
  throw std::invalid_argument(where + ": field '" + std::string(key) + "' must be one of " + known);
}

template <typename T>
T optional_field(const nlohmann::json& j, std::string_view key, const std::string& where,
                 T fallback = T{}) {
  return j.contains(key) ? core::field<T>(j, key, where) : std::move(fallback);
}

nlohmann::json object_field(const nlohmann::json& j, std::string_view key,
                            const std::string& where) {
  const nlohmann::json& v = core::required_field(j, key, where);
  if (!v.is_object()) {
    throw std::invalid_argument(where + ": field '" + std::string(key) + "' must be an object");
  }
  return v;
}

nlohmann::json to_json(const StageRecord& r) {
  nlohmann::json j = {{"name", r.name}, {"status", to_string(r.status)}};
  if (!r.started.empty()) {
    j["started"] = r.started;
  }
  if (r.ms) {
    j["ms"] = *r.ms;
  }
  if (r.io_ms) {
    j["io_ms"] = {
        {"encode", r.io_ms->encode_ms}, {"write", r.io_ms->write_ms}, {"read", r.io_ms->read_ms}};
  }
  if (r.status != StageState::pending && r.status != StageState::running) {
    j["artifacts"] = r.artifacts;
  }
  if (!r.metrics.is_null()) {
    j["metrics"] = r.metrics;
  }
  if (!r.reason.empty()) {
    j["reason"] = r.reason;
  }
  if (!r.error.empty()) {
    j["error"] = r.error;
  }
  if (!r.reused_from.empty()) {
    j["reused_from"] = r.reused_from;
  }
  return j;
}

StageRecord stage_from_json(const nlohmann::json& j, const std::string& where) {
  core::require_only_fields(j,
                            {"name", "status", "started", "ms", "io_ms", "artifacts", "metrics",
                             "reason", "error", "reused_from"},
                            where);
  StageRecord r;
  r.name = core::field<std::string>(j, "name", where);
  r.status = state_from(kStageStates, j, "status", where);
  r.started = optional_field<std::string>(j, "started", where);
  if (j.contains("ms")) {
    r.ms = core::field<double>(j, "ms", where);
  }
  if (j.contains("io_ms")) {
    const nlohmann::json& io = j.at("io_ms");
    const std::string at = where + ".io_ms";
    core::require_only_fields(io, {"encode", "write", "read"}, at);
    r.io_ms = IoSpent{core::field<double>(io, "encode", at), core::field<double>(io, "write", at),
                      core::field<double>(io, "read", at)};
  }
  r.artifacts = optional_field<std::vector<std::string>>(j, "artifacts", where);
  if (j.contains("metrics")) {
    r.metrics = object_field(j, "metrics", where);
  }
  r.reason = optional_field<std::string>(j, "reason", where);
  r.error = optional_field<std::string>(j, "error", where);
  r.reused_from = optional_field<std::string>(j, "reused_from", where);
  return r;
}

}  // namespace

std::string_view to_string(StageState s) {
  const auto* it = std::find_if(kStageStates.begin(), kStageStates.end(),
                                [&](const auto& entry) { return entry.first == s; });
  return it == kStageStates.end() ? "unknown" : it->second;
}

std::string_view to_string(ManifestState s) {
  const auto* it = std::find_if(kManifestStates.begin(), kManifestStates.end(),
                                [&](const auto& entry) { return entry.first == s; });
  return it == kManifestStates.end() ? "unknown" : it->second;
}

const StageRecord* Manifest::stage(std::string_view name) const {
  const auto it = std::find_if(stages.begin(), stages.end(),
                               [&](const StageRecord& r) { return r.name == name; });
  return it == stages.end() ? nullptr : &*it;
}

nlohmann::json to_json(const Manifest& m) {
  nlohmann::json j = {
      {"format", Manifest::kFormat},
      {"state", to_string(m.state)},
      {"created", m.created},
      {"versions", {{"easel", m.easel_version}, {"opencv", m.opencv_version}}},
      {"inputs", m.inputs},
      {"parameters", m.parameters},
      {"arm", m.arm},
      {"stages", nlohmann::json::array()},
  };
  for (const auto& s : m.stages) {
    j["stages"].push_back(to_json(s));
  }
  if (!m.finished.empty()) {
    j["finished"] = m.finished;
  }
  if (!m.parent.empty()) {
    j["parent"] = m.parent;
  }
  if (!m.error.empty()) {
    j["error"] = m.error;
  }
  if (!m.alarm.empty()) {
    j["alarm"] = m.alarm;
  }
  if (m.painted) {
    j["painted"] = *m.painted;
  }
  if (!m.nothing_painted.empty()) {
    j["nothing_painted"] = m.nothing_painted;
  }
  return j;
}

Manifest manifest_from_json(const nlohmann::json& j) {
  const std::string where = "manifest";
  core::require_only_fields(
      j,
      {"format", "state", "created", "finished", "versions", "inputs", "parameters", "arm",
       "stages", "parent", "error", "alarm", "painted", "nothing_painted"},
      where);
  if (core::field<std::string>(j, "format", where) != Manifest::kFormat) {
    throw std::invalid_argument(where + ": format must be " + std::string(Manifest::kFormat));
  }
  Manifest m;
  m.state = state_from(kManifestStates, j, "state", where);
  m.created = core::field<std::string>(j, "created", where);
  m.finished = optional_field<std::string>(j, "finished", where);
  const nlohmann::json versions = object_field(j, "versions", where);
  m.easel_version = optional_field<std::string>(versions, "easel", where + ".versions");
  m.opencv_version = optional_field<std::string>(versions, "opencv", where + ".versions");
  m.inputs = object_field(j, "inputs", where);
  m.parameters = object_field(j, "parameters", where);
  m.arm = optional_field<std::string>(j, "arm", where, "model");
  const nlohmann::json& stages = core::required_field(j, "stages", where);
  if (!stages.is_array()) {
    throw std::invalid_argument(where + ": field 'stages' must be an array");
  }
  for (std::size_t i = 0; i < stages.size(); ++i) {
    m.stages.push_back(stage_from_json(stages[i], where + ".stages[" + std::to_string(i) + "]"));
  }
  m.parent = optional_field<std::string>(j, "parent", where);
  m.error = optional_field<std::string>(j, "error", where);
  m.alarm = optional_field<std::string>(j, "alarm", where);
  if (j.contains("painted")) {
    m.painted = core::field<bool>(j, "painted", where);
  }
  m.nothing_painted = optional_field<std::string>(j, "nothing_painted", where);
  return m;
}

Manifest read_manifest(const std::filesystem::path& job_dir) {
  // A manifest is a few KiB; anything much larger is not one of ours (and is not read whole).
  constexpr std::uintmax_t kMaxManifestBytes = 16ULL << 20;
  const std::filesystem::path file = job_dir / "manifest.json";
  try {
    if (std::filesystem::file_size(file) > kMaxManifestBytes) {
      throw std::invalid_argument("larger than 16 MiB: not a manifest");
    }
    return manifest_from_json(core::read_json(read_file(file), {.max_bytes = kMaxManifestBytes}));
  } catch (const std::exception& e) {
    throw std::runtime_error(file.string() + ": " + e.what());
  }
}

}  // namespace easel::pipeline
