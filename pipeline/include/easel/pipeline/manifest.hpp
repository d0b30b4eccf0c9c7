#pragma once
// The job's record (`manifest.json`, format easel-job-manifest/1) as typed values: what run_job
// checkpoints after every stage transition, what a resume, a rerun and a restarted server read
// back. JSON only at the file's edge (to_json / manifest_from_json); the stage's own figures
// (`metrics`), the recorded inputs and the resolved parameters stay JSON, as each stage defines
// them.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace easel::pipeline {

/// A stage's record of where it is. `succeeded` and `skipped` are finished (a resume keeps them
/// while their artifacts exist); `cancelled` stopped at a checkpoint inside the stage and counts
/// for nothing.
enum class StageState { pending, running, succeeded, skipped, failed, cancelled };
/// The job's state as the manifest says it (the run's JobOutcome, or still running).
enum class ManifestState { running, succeeded, failed, cancelled };

[[nodiscard]] std::string_view to_string(StageState s);
[[nodiscard]] std::string_view to_string(ManifestState s);

/// What of a stage's wall time went to its files (JobDirectory::io_times).
struct IoSpent {
  double encode_ms = 0;
  double write_ms = 0;
  double read_ms = 0;
  bool operator==(const IoSpent&) const = default;
};

struct StageRecord {
  std::string name;
  StageState status = StageState::pending;
  std::string started;                 ///< ISO 8601 UTC; empty before it first ran
  std::optional<double> ms;            ///< wall time of the run that succeeded or failed
  std::optional<IoSpent> io_ms;        ///< of a succeeded run
  std::vector<std::string> artifacts;  ///< what it wrote (all of it, or up to its stop)
  nlohmann::json metrics;              ///< the stage's own figures; null when it gave none
  std::string reason;                  ///< why it was skipped
  std::string error;                   ///< why it failed
  std::string reused_from;             ///< a rerun's parent job it was taken from, or empty

  /// A record of just its name and state (the other fields empty).
  [[nodiscard]] static StageRecord of(std::string name, StageState status = StageState::pending) {
    StageRecord r;
    r.name = std::move(name);
    r.status = status;
    return r;
  }
  [[nodiscard]] bool finished() const {
    return status == StageState::succeeded || status == StageState::skipped;
  }
  bool operator==(const StageRecord&) const = default;
};

struct Manifest {
  static constexpr std::string_view kFormat = "easel-job-manifest/1";
  ManifestState state = ManifestState::running;
  std::string created;   ///< ISO 8601 UTC
  std::string finished;  ///< ISO 8601 UTC, once succeeded
  std::string easel_version;
  std::string opencv_version;
  nlohmann::json inputs = nlohmann::json::object();      ///< per input: path, bytes, fingerprint…
  nlohmann::json parameters = nlohmann::json::object();  ///< resolved, defaults filled in
  std::string arm = "model";        ///< the paint stage's arm spec (manifests before it: the model)
  std::vector<StageRecord> stages;  ///< ingest first, then the job's stages in order
  std::string parent;               ///< the job a rerun started from, or empty
  std::string error;                ///< one line, when failed or cancelled
  std::string alarm;                ///< an ArmAlarm a stage ended with (the arm may be moving)
  /// Set once succeeded: whether paint went on the canvas, and if not, why (nothing_painted).
  std::optional<bool> painted;
  std::string nothing_painted;

  /// The record of stage `name`, or null.
  [[nodiscard]] const StageRecord* stage(std::string_view name) const;
  bool operator==(const Manifest&) const = default;
};

[[nodiscard]] nlohmann::json to_json(const Manifest& m);
/// Reads a manifest as to_json writes it. Throws std::invalid_argument naming the field for an
/// unknown key, a missing or mistyped one, another format or an unknown state.
[[nodiscard]] Manifest manifest_from_json(const nlohmann::json& j);
/// Reads a job directory's manifest.json (bounded like every JSON from outside: a damaged or
/// foreign file is refused, never trusted). Throws std::runtime_error naming the file and why.
[[nodiscard]] Manifest read_manifest(const std::filesystem::path& job_dir);

}  // namespace easel::pipeline
