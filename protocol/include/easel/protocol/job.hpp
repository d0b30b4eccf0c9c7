#pragma once
// The job as the API shows it (GET /v1/jobs/{id}). The server's store keeps the same fields, so the
// wire type and the stored row cannot drift apart.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace easel::protocol {

/// queued → running → succeeded | failed | cancelled; interrupted when a restart could not resume
/// it. paused: held in the queue (paused before it started) or at a checkpoint of a running stage;
/// resuming makes it queued or running again. awaiting_canvas ("awaiting-canvas"): a running job
/// whose arm has no canvas camera waits, after a painted round, for a photo of the canvas
/// (POST /v1/jobs/{id}/canvas); it is running again once the photo arrives.
enum class JobState {
  queued,
  running,
  paused,
  succeeded,
  failed,
  cancelled,
  interrupted,
  awaiting_canvas
};

[[nodiscard]] const char* to_string(JobState s);
/// Throws std::invalid_argument naming the unknown value.
[[nodiscard]] JobState job_state_from_string(const std::string& s);
/// succeeded, failed, cancelled and interrupted never change again.
[[nodiscard]] bool is_terminal(JobState s);

struct Job {
  std::string id;
  JobState state = JobState::queued;
  std::string stage;                  ///< the current stage, or the last one that ran
  int stage_index = 0;                ///< 0-based position of `stage`
  int stage_count = 0;                ///< stages in this job (0 until it starts)
  double progress = 0.0;              ///< whole job, in [0, 1]
  std::optional<double> eta_seconds;  ///< estimate while running
  std::string created;                ///< RFC 3339 UTC
  std::string updated;                ///< RFC 3339 UTC
  std::string error;  ///< why it failed, was cancelled or interrupted; empty otherwise
  /// Set when the job ended without the arm's controller confirming the arm at rest: a person must
  /// check the arm ("the arm may still be moving: check the pendant …"). Empty otherwise.
  std::string alarm;
  /// Set when the job succeeded without putting any paint on the canvas: why (a stage on the way
  /// was skipped and its reason, or the plan had no strokes). Empty otherwise.
  std::string nothing_painted;
  /// The job this one reruns (POST /v1/jobs/{id}:rerun); empty for a job of its own.
  std::string parent;
  /// The server (fleet node, `easel serve --node`) that runs the job or ran it last; empty until
  /// one takes it from the queue.
  std::string node;
  /// What the job asked to be painted with (POST /v1/jobs fields `arm` and `node`); empty: any.
  std::string requested_arm;
  std::string requested_node;
  std::vector<std::string> artifacts;  ///< names fetchable under /v1/jobs/{id}/artifacts/
  std::uint64_t last_seq = 0;          ///< sequence number of the job's latest event
};

/// Adds "links" (self, events, artifacts) when serialising; from_json ignores them.
void to_json(nlohmann::json& j, const Job& job);
/// Strict: missing required fields, wrong types and unknown states throw nlohmann::json::exception
/// or std::invalid_argument naming the field.
void from_json(const nlohmann::json& j, Job& job);

/// GET /v1/jobs: newest first.
struct JobList {
  std::vector<Job> jobs;
};
void to_json(nlohmann::json& j, const JobList& list);
void from_json(const nlohmann::json& j, JobList& list);

}  // namespace easel::protocol
