#pragma once
// Running one job: validate the inputs and parameters, then run the stages in order, checkpointing
// every artifact and the manifest to the job directory. The CLI and the server both call run_job.

#include <atomic>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "easel/pipeline/admission.hpp"
#include "easel/pipeline/arm.hpp"
#include "easel/pipeline/image_header.hpp"
#include "easel/pipeline/job_control.hpp"
#include "easel/pipeline/manifest.hpp"
#include "easel/pipeline/observer.hpp"
#include "easel/pipeline/stage.hpp"

namespace easel::pipeline {

/// What the user gives: a stereo pair, optionally the empty scene and a calibration, and
/// parameters.
/// A person's corrections to the cut (perception/guidance.hpp), in the pixels of the left image
/// (the view the later stages segment). Any combination; docs/perception-guidance.md.
struct GuidanceInputs {
  std::optional<std::string> box;  ///< "x,y,width,height" (parse_box); the object lies inside
  /// A picture of the left image's size: dark (<= 63) background, light (>= 192) foreground,
  /// anything between unmarked (perception::MarkingThresholds).
  std::optional<std::filesystem::path> scribbles;
  /// 0 / 128 / 255, or an alphamat-style trimap (read with the same thresholds); replaces the
  /// automatic trimap.
  std::optional<std::filesystem::path> trimap;
  /// The object's mask (> 127 foreground); replaces the background stage's rough mask.
  std::optional<std::filesystem::path> mask;
  [[nodiscard]] bool empty() const { return !box && !scribbles && !trimap && !mask; }
};

struct JobInputs {
  std::filesystem::path left;
  std::filesystem::path right;
  std::optional<std::filesystem::path> background_left;
  std::optional<std::filesystem::path> background_right;
  std::optional<std::filesystem::path> calibration;  ///< OpenCV FileStorage YAML
  GuidanceInputs guidance;
  nlohmann::json params = nlohmann::json::object();  ///< {"<stage>": {<parameter>: value}}
};

/// The inputs of a rerun of the job in `parent` (RunOptions::parent): the images and calibration
/// its ingest stage kept, its parameters, and its guidance; the caller then changes what the rerun
/// changes (new guidance replaces all of the old; parameters are merged, RFC 7386). Throws
/// InputError naming "parent" when `parent` holds no finished ingest.
[[nodiscard]] JobInputs inputs_of_job(const std::filesystem::path& parent);

struct RunOptions {
  bool resume = true;  ///< continue after the last finished stage when the job directory matches
  bool force = false;  ///< replace an existing job directory that is not resumed (another job, or
                       ///< this one when resume is false)
  InputLimits limits;
  /// The arm the paint stage paints with (make_arm); null paints on the 2D paint model. Its spec
  /// is recorded in the manifest ("arm") and is part of what makes a job the same job.
  std::shared_ptr<Arm> arm;
  /// A rerun: the finished job directory these inputs come from (the same images; other guidance
  /// or parameters). The new job starts with the parent's finished stages up to the first that the
  /// change affects (its parameters differ, or it reads the guidance or the arm and they differ),
  /// their artifacts linked, not recomputed; the manifest records the parent. Only when the job
  /// directory does not already hold this job.
  std::optional<std::filesystem::path> parent;
  /// How the manifest names the parent (reused_from, parent); empty: the parent folder's name.
  std::string parent_id;
  /// With `parent`: redo this stage and those after it even if nothing they read changed.
  std::optional<std::string> from_stage;
  /// Pause, resume and cancel from another thread (job_control.hpp): consulted between stages and
  /// at every StageContext::checkpoint(); the one cancellation token (the CLI's Ctrl+C too).
  JobControl* control = nullptr;
};

/// What run_job returns: the final manifest (also at <dir>/manifest.json).
/// How a run of a job ended (the manifest's "state" says the same to people and tools).
enum class JobOutcome {
  succeeded,  ///< every stage finished or was skipped
  failed,     ///< a stage failed: `error` says which and why
  cancelled,  ///< stopped at a checkpoint (RunOptions::control); resumable
};

struct JobResult {
  Manifest manifest;
  JobOutcome outcome = JobOutcome::failed;
  [[nodiscard]] bool succeeded() const { return outcome == JobOutcome::succeeded; }
  std::string error;  ///< one line, when not succeeded
  std::string alarm;  ///< the ArmAlarm a stage ended with (the arm may still be moving), or empty
  /// What the stage that failed or was cancelled wrote before it stopped (the canvas painted so
  /// far); also in its manifest record. Finished stages' artifacts are in their records.
  std::vector<std::string> unfinished_artifacts;
  /// A job that succeeded without putting paint on the canvas: why (the first stage on the way
  /// that was skipped and its reason, a plan without strokes, or no paint stage). Also the
  /// manifest's "nothing_painted", beside "painted": false. Empty when it painted.
  std::string nothing_painted;
};

/// The reason a finished manifest painted nothing, or empty when its paint stage executed strokes.
[[nodiscard]] std::string nothing_painted_reason(const Manifest& manifest);

/// Parses a params.json file (an object of stage sections). Throws ParamError.
[[nodiscard]] nlohmann::json load_params_file(const std::filesystem::path& path);

/// Configures every stage from `params` (an object of stage sections, each optional) and returns
/// the resolved parameters, defaults filled in. Throws ParamError naming the field, or a section
/// that names no stage. The one check of a job's parameters: run_job and the server's admission.
nlohmann::json configure_stages(StageList& stages, const nlohmann::json& params);

/// After configure_stages: each stage's check_image_size for a stereo pair of this size.
void check_image_size(const StageList& stages, int width, int height);

/// Validates the inputs (existence, size limits, decodable images, consistent sizes) and the
/// parameters against `stages`, creates or resumes the job directory `out`, and runs. Throws
/// InputError or ParamError before anything is written when the job cannot start; a stage failure
/// is recorded in the manifest and returned (succeeded = false).
JobResult run_job(const JobInputs& inputs, StageList& stages, const std::filesystem::path& out,
                  Observer& observer, const RunOptions& options = {});

/// The artifacts of every stage that the manifest in job directory `dir` records as finished and
/// whose files are all there, in stage order; empty when there is no readable manifest. What a
/// restarted server lists for a job whose last stage finished just before the process was killed.
[[nodiscard]] std::vector<std::string> finished_artifacts(const std::filesystem::path& dir);

/// The stages of a standard job, in order, as they exist in this build.
[[nodiscard]] StageList default_stages();

}  // namespace easel::pipeline
