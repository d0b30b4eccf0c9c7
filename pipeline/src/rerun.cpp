#include "rerun.hpp"

#include <algorithm>

#include "easel/pipeline/admission.hpp"
#include "easel/pipeline/errors.hpp"
#include "easel/pipeline/job.hpp"
#include "stages/stereo_artifacts.hpp"

namespace easel::pipeline::detail {
namespace {

namespace fs = std::filesystem;

nlohmann::json guidance_identity(const nlohmann::json& inputs) {
  nlohmann::json id = nlohmann::json::object();
  for (const auto& item : inputs.items()) {
    if (item.key() == "box" || is_guidance_picture(item.key())) {
      id[item.key()] = item.value().value("fingerprint", "");
    }
  }
  return id;
}

bool finished(const StageRecord& record, const fs::path& parent) {
  return record.finished() &&
         std::all_of(record.artifacts.begin(), record.artifacts.end(), [&](const std::string& a) {
           std::error_code ec;
           return is_valid_artifact_name(a) && fs::is_regular_file(parent / a, ec);
         });
}

void link_or_copy(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::remove(to, ec);
  fs::create_hard_link(from, to, ec);
  if (ec) {
    fs::copy_file(from, to, fs::copy_options::overwrite_existing);
  }
}

}  // namespace

bool is_guidance_artifact(const std::string& name) {
  namespace a = stages::artifacts;
  return name == a::kGuidanceBox || name == a::kGuidanceScribbles || name == a::kGuidanceTrimap ||
         name == a::kGuidanceMask;
}

RerunPlan plan_rerun(const fs::path& parent, const nlohmann::json& inputs,
                     const nlohmann::json& params, const std::string& arm, const StageList& stages,
                     const std::optional<std::string>& from_stage, const std::string& parent_id) {
  RerunPlan plan;
  plan.parent = parent;
  plan.parent_id = parent_id.empty() ? parent.filename().string() : parent_id;
  try {
    plan.parent_manifest = read_manifest(parent);
  } catch (const std::exception& e) {
    throw InputError("parent", parent.string() + " is not a job directory: " + e.what());
  }
  const auto& old_stages = plan.parent_manifest.stages;
  if (old_stages.size() != stages.size() + 1) {
    throw InputError("parent", parent.string() + " was run with other stages");
  }
  bool known = !from_stage;
  for (const auto& s : stages) {
    known = known || s->name() == *from_stage;
  }
  if (!known) {
    throw InputError("from_stage", "no stage named '" + *from_stage + "'");
  }
  const nlohmann::json& old_params = plan.parent_manifest.parameters;
  const bool guidance_changed =
      guidance_identity(plan.parent_manifest.inputs) != guidance_identity(inputs);
  const bool arm_changed = plan.parent_manifest.arm != arm;
  std::size_t first = stages.size() + 1;
  for (std::size_t i = 0; i < stages.size() && first > stages.size(); ++i) {
    const Stage& s = *stages[i];
    const std::string name = s.name();
    if (old_stages[i + 1].name != name) {
      throw InputError("parent", parent.string() + " was run with other stages");
    }
    if (from_stage && *from_stage == name) {
      plan.why = "asked for";
    } else if (old_params.value(name, nlohmann::json()) != params.value(name, nlohmann::json())) {
      plan.why = "its parameters changed";
    } else if (s.reads_guidance() && guidance_changed) {
      plan.why = "the guidance changed";
    } else if (s.reads_arm() && arm_changed) {
      plan.why = "the arm changed";
    } else {
      continue;
    }
    first = i + 1;
    plan.first_redone = name;
  }
  while (plan.reused < static_cast<int>(first) &&
         finished(old_stages[static_cast<std::size_t>(plan.reused)], parent)) {
    ++plan.reused;
  }
  return plan;
}

void apply_rerun(const RerunPlan& plan, JobDirectory& dir, Manifest& manifest) {
  for (int i = 0; i < plan.reused; ++i) {
    const auto at = static_cast<std::size_t>(i);
    StageRecord record = plan.parent_manifest.stages[at];
    std::vector<std::string> kept;
    for (const auto& name : record.artifacts) {
      if (i == 0 && is_guidance_artifact(name)) {
        continue;
      }
      link_or_copy(plan.parent / name, dir.path(name));
      kept.push_back(name);
    }
    record.artifacts = std::move(kept);
    record.reused_from = plan.parent_id;
    manifest.stages[at] = std::move(record);
  }
  manifest.parent = plan.parent_id;
}

}  // namespace easel::pipeline::detail

namespace easel::pipeline {

JobInputs inputs_of_job(const std::filesystem::path& parent) {
  namespace a = stages::artifacts;
  Manifest manifest;
  try {
    manifest = read_manifest(parent);
  } catch (const std::exception& e) {
    throw InputError("parent", parent.string() + " is not a job directory: " + e.what());
  }
  const JobDirectory dir(parent);
  if (!dir.has(a::kLeft) || !dir.has(a::kRight)) {
    throw InputError("parent", parent.string() + " holds no ingested stereo pair");
  }
  JobInputs in;
  in.left = dir.path(a::kLeft);
  in.right = dir.path(a::kRight);
  const auto optional = [&](const char* name) -> std::optional<std::filesystem::path> {
    if (!dir.has(name)) {
      return std::nullopt;
    }
    return dir.path(name);
  };
  in.background_left = optional(a::kBackgroundLeft);
  in.background_right = optional(a::kBackgroundRight);
  in.calibration = optional(a::kCalibration);
  in.params = manifest.parameters;
  in.guidance.scribbles = optional(a::kGuidanceScribbles);
  in.guidance.trimap = optional(a::kGuidanceTrimap);
  in.guidance.mask = optional(a::kGuidanceMask);
  if (dir.has(a::kGuidanceBox)) {
    try {
      const auto b = dir.read_json(a::kGuidanceBox).at("box").get<std::vector<int>>();
      in.guidance.box = box_text(cv::Rect(b.at(0), b.at(1), b.at(2), b.at(3)));
    } catch (const std::exception& e) {
      throw InputError("parent", std::string(a::kGuidanceBox) + ": " + e.what());
    }
  }
  return in;
}

}  // namespace easel::pipeline
