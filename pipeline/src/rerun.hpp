#pragma once
// A rerun (RunOptions::parent): which of the parent job's finished stages a new job may take
// as they are, and taking them (private to the pipeline).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "easel/pipeline/job_directory.hpp"
#include "easel/pipeline/manifest.hpp"
#include "easel/pipeline/stage.hpp"

namespace easel::pipeline::detail {

struct RerunPlan {
  std::filesystem::path parent;
  std::string parent_id;  ///< as the manifest names it
  Manifest parent_manifest;
  int reused = 0;            ///< manifest stage records (ingest first) taken from the parent
  std::string first_redone;  ///< the first stage run again ("" when every stage is reused)
  std::string why;           ///< what changed for it
};

/// Reads the parent's manifest and finds the first stage the change affects: `from_stage`, a
/// stage whose parameters differ, one that reads the guidance when the guidance differs, one
/// that reads the arm when the arm differs. Throws InputError naming "parent" (no such job, or a
/// job of other stages) or "from_stage" (no such stage).
[[nodiscard]] RerunPlan plan_rerun(const std::filesystem::path& parent,
                                   const nlohmann::json& inputs, const nlohmann::json& params,
                                   const std::string& arm, const StageList& stages,
                                   const std::optional<std::string>& from_stage,
                                   const std::string& parent_id);

/// Links the reused stages' artifacts into `dir` (hard links, else copies) and puts their records
/// into `manifest` marked reused_from; the parent's guidance pictures are left out (the new job
/// writes its own). Records the parent in the manifest.
void apply_rerun(const RerunPlan& plan, JobDirectory& dir, Manifest& manifest);

/// The guidance artifacts of the ingest stage (stereo_artifacts.hpp).
[[nodiscard]] bool is_guidance_artifact(const std::string& name);

}  // namespace easel::pipeline::detail
