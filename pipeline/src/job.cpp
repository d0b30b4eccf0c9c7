#include "easel/pipeline/job.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/core/version.hpp>
#include <set>

#include "easel/core/folder_lock.hpp"
#include "easel/pipeline/errors.hpp"
#include "easel/pipeline/job_directory.hpp"
#include "easel/pipeline/manifest.hpp"
#include "easel/pipeline/params.hpp"
#include "easel/pipeline/version.hpp"
#include "inputs.hpp"
#include "rerun.hpp"
#include "stages/stereo_artifacts.hpp"

namespace easel::pipeline {
namespace {

constexpr const char* kManifest = "manifest.json";
constexpr const char* kIngest = "ingest";
constexpr const char* kModelArm = "model";

std::string now_iso8601() {
  const auto t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

Manifest fresh_manifest(const nlohmann::json& inputs, const nlohmann::json& params,
                        const std::string& arm, const StageList& stages) {
  Manifest m;
  m.created = now_iso8601();
  m.easel_version = kVersion;
  m.opencv_version = CV_VERSION;
  m.inputs = inputs;
  m.parameters = params;
  m.arm = arm;
  m.stages.push_back(StageRecord::of(kIngest));
  for (const auto& s : stages) {
    m.stages.push_back(StageRecord::of(s->name()));
  }
  return m;
}

// The inputs as they identify a job: fingerprints and sizes, not paths (a moved file is the same
// job).
std::map<std::string, std::string> identity(const nlohmann::json& inputs) {
  std::map<std::string, std::string> id;
  for (const auto& [name, input] : inputs.items()) {
    const auto fingerprint = input.is_object() ? input.find("fingerprint") : input.end();
    id[name] = fingerprint != input.end() && fingerprint->is_string()
                   ? fingerprint->get<std::string>()
                   : std::string();
  }
  return id;
}

// Painting the same plan with another arm is another job (the canvas differs). Manifests written
// before the arm was recorded painted on the model.
bool same_job(const Manifest& old_manifest, const nlohmann::json& inputs,
              const nlohmann::json& params, const std::string& arm) {
  return identity(old_manifest.inputs) == identity(inputs) && old_manifest.parameters == params &&
         old_manifest.arm == arm && !old_manifest.stages.empty();
}

bool cancel_requested(const RunOptions& options) {
  return options.control != nullptr && options.control->cancelled();
}

bool finished_with_artifacts(const StageRecord& stage, const JobDirectory& dir) {
  return stage.finished() && std::all_of(stage.artifacts.begin(), stage.artifacts.end(),
                                         [&](const std::string& a) { return dir.has(a); });
}

// The person's guidance as the trimap stage reads it, through a StageContext (the ingest stage) or
// a JobDirectory (a rerun that took the parent's ingest). Returns the artifacts written.
template <typename Writer>
std::vector<std::string> write_guidance(const detail::LoadedInputs& in, Writer& w) {
  namespace a = stages::artifacts;
  std::vector<std::string> written;
  if (in.box) {
    const nlohmann::json box = {{"box", {in.box->x, in.box->y, in.box->width, in.box->height}}};
    w.write_text(a::kGuidanceBox, box.dump() + "\n");
    written.emplace_back(a::kGuidanceBox);
  }
  const std::pair<const char*, const cv::Mat*> pictures[] = {{a::kGuidanceScribbles, &in.scribbles},
                                                             {a::kGuidanceTrimap, &in.trimap},
                                                             {a::kGuidanceMask, &in.mask}};
  for (const auto& [name, picture] : pictures) {
    if (picture->empty()) {
      continue;
    }
    w.write_image(name, *picture);
    written.emplace_back(name);
  }
  return written;
}

void write_ingest(const detail::LoadedInputs& in, StageContext& ctx) {
  const auto store = [&](const std::string& input, const cv::Mat& image) {
    if (const auto it = in.uploaded_png.find(input); it != in.uploaded_png.end()) {
      ctx.write_image(input + ".png", image, it->second);
    } else {
      ctx.write_image(input + ".png", image);
    }
  };
  store("left", in.left);
  store("right", in.right);
  if (!in.background_left.empty()) {
    store("background_left", in.background_left);
    store("background_right", in.background_right);
  }
  if (!in.calibration_yaml.empty()) {
    ctx.write_text("calibration.yml", in.calibration_yaml);
  }
  (void)write_guidance(in, ctx);
}

// What a failed stage's record says. OpenCV's what() carries its version, source file and line
// ("OpenCV(4.6.0) ./modules/core/src/persistence.cpp:694: error: ..."), which mean nothing to the
// job's user: the record keeps OpenCV's reason and function; StageEvent::detail has the whole text.
std::string failure_reason(const std::exception& e) {
  // The job's error names the stage already.
  if (const auto* stage_error = dynamic_cast<const StageError*>(&e)) {
    return stage_error->reason();
  }
  const auto* cv_error = dynamic_cast<const cv::Exception*>(&e);
  if (cv_error == nullptr) {
    return e.what();
  }
  std::string reason = "OpenCV: " + cv_error->err;
  if (!cv_error->func.empty()) {
    reason += " (in " + cv_error->func + ")";
  }
  return reason;
}

// A stage that failed or was cancelled: its writes still running end before the record is
// written (their own errors add nothing to the stage's).
void finish_writes_quietly(JobDirectory& dir) {
  try {
    dir.finish_writes();
  } catch (const std::exception&) {  // NOLINT(bugprone-empty-catch): the stage's error is the news
  }
  dir.set_write_behind(false);
}

// What of a stage's `ms` went to its files (the rest is its computing).
IoSpent io_spent(const JobDirectory::IoTimes& before, const JobDirectory::IoTimes& after) {
  return {after.encode_ms - before.encode_ms, after.write_ms - before.write_ms,
          after.read_ms - before.read_ms};
}

// A rerun's new job directory: the parent's stages before the first the change affects, and, when
// the parent's ingest was taken, this job's own guidance beside it.
void start_from_parent(const detail::RerunPlan& plan, const detail::LoadedInputs& loaded,
                       JobDirectory& dir, Manifest& manifest, Observer& observer) {
  detail::apply_rerun(plan, dir, manifest);
  if (plan.reused > 0) {
    for (auto& name : write_guidance(loaded, dir)) {
      manifest.stages.front().artifacts.push_back(std::move(name));
    }
  }
  observer.on_log(LogLevel::info,
                  "rerun of " + plan.parent_id + ": " + std::to_string(plan.reused) +
                      " stage(s) reused" +
                      (plan.first_redone.empty()
                           ? std::string(", nothing changed")
                           : ", from '" + plan.first_redone + "' on again (" + plan.why + ")"));
}

constexpr const char* kJobLock = ".easel-lock";

core::FolderLock lock_job_dir(const std::filesystem::path& out) {
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec || !std::filesystem::is_directory(out)) {
    throw InputError("out", out.string() + " cannot be made a job directory" +
                                (ec ? ": " + ec.message() : std::string(" (not a folder)")));
  }
  try {
    return core::FolderLock::acquire(out / kJobLock, "easel pid " + std::to_string(::getpid()));
  } catch (const core::FolderBusy& e) {
    throw InputError("out", e.what());
  }
}

bool holds_only_lock(const std::filesystem::path& out) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(out, ec)) {
    if (entry.path().filename() != kJobLock) {
      return false;
    }
  }
  return true;
}

// --force: the lock file stays (removing it would let another process lock a new file while
// this one still holds the old one).
void remove_all_but_lock(const std::filesystem::path& out) {
  for (const auto& entry : std::filesystem::directory_iterator(out)) {
    if (entry.path().filename() != kJobLock) {
      std::filesystem::remove_all(entry.path());
    }
  }
}

}  // namespace

nlohmann::json configure_stages(StageList& stages, const nlohmann::json& params) {
  if (!params.is_object()) {
    throw ParamError("params", "must be a JSON object of stage sections");
  }
  std::set<std::string> names;
  nlohmann::json resolved = nlohmann::json::object();
  for (auto& s : stages) {
    names.insert(s->name());
    const nlohmann::json section =
        params.contains(s->name()) ? params.at(s->name()) : nlohmann::json();
    resolved[s->name()] = s->configure(section);
  }
  for (const auto& item : params.items()) {
    if (!names.contains(item.key())) {
      std::string known;
      for (const auto& n : names) {
        known += (known.empty() ? "" : ", ") + n;
      }
      throw ParamError(item.key(), "is not a stage of this job (stages: " + known + ")");
    }
  }
  return resolved;
}

void check_image_size(const StageList& stages, int width, int height) {
  for (const auto& s : stages) {
    s->check_image_size(width, height);
  }
}

nlohmann::json load_params_file(const std::filesystem::path& path) {
  std::string text;
  try {
    text = read_file(path);
  } catch (const std::exception& e) {
    throw ParamError("params", e.what());
  }
  return parse_params(text, 1U << 20);
}

std::vector<std::string> finished_artifacts(const std::filesystem::path& dir) {
  // The file is ours but may be damaged (wrong types, names that are not artifact names), and the
  // file system may refuse a path (a loop of symbolic links): then nothing is listed, and one
  // damaged job directory never stops a server's start.
  try {
    const Manifest manifest = read_manifest(dir);
    const JobDirectory job_dir(dir);
    std::vector<std::string> names;
    for (const auto& stage : manifest.stages) {
      if (!finished_with_artifacts(stage, job_dir)) {
        continue;
      }
      for (const auto& name : stage.artifacts) {
        if (!is_valid_artifact_name(name)) {
          return {};
        }
        names.push_back(name);
      }
    }
    return names;
  } catch (const std::exception&) {
    return {};
  }
}

namespace {

// The manifest a run starts from: the job directory's own when it holds this job and may resume,
// none otherwise (the directory emptied with `force`, or refused naming "out").
std::optional<Manifest> open_manifest(const std::filesystem::path& out,
                                      const nlohmann::json& description,
                                      const nlohmann::json& params, const std::string& arm,
                                      const RunOptions& options, Observer& observer) {
  std::error_code ec;
  if (!std::filesystem::exists(out / kManifest, ec)) {
    if (!holds_only_lock(out)) {
      throw InputError("out", out.string() + " exists, is not empty and is not a job directory");
    }
    return std::nullopt;
  }
  std::optional<Manifest> old;
  try {
    old = read_manifest(out);
  } catch (const std::exception&) {  // NOLINT(bugprone-empty-catch): unreadable is another job
  }
  const bool same = old && same_job(*old, description, params, arm);
  if (same && options.resume) {
    observer.on_log(LogLevel::info, "resuming the job in " + out.string());
    // The writes a kill cut short; their stages are redone.
    (void)remove_unfinished_writes(out);
    return old;
  }
  if (options.force) {
    remove_all_but_lock(out);
    return std::nullopt;
  }
  if (same) {
    throw InputError("out", out.string() +
                                " already holds this job; allow resuming or pass --force to run "
                                "it again from the start");
  }
  throw InputError("out", out.string() +
                              " holds a different job (other inputs or parameters); choose "
                              "another folder or pass --force to replace it");
}

// One run of a job's stages over its directory.
struct JobRun {
  const detail::LoadedInputs& loaded;
  StageList& stages;
  Observer& observer;
  const RunOptions& options;
  JobDirectory& dir;
  Manifest& manifest;
  JobResult& result;
  int count;  ///< the stages and ingest
};

// The run ends here with `outcome` and `error` (the manifest written).
void end_run(JobRun& run, JobOutcome outcome, const std::string& error) {
  run.manifest.state =
      outcome == JobOutcome::cancelled ? ManifestState::cancelled : ManifestState::failed;
  run.manifest.error = error;
  run.dir.write_json(kManifest, to_json(run.manifest));
  run.result.outcome = outcome;
  run.result.manifest = run.manifest;
  run.result.error = error;
}

enum class Due {
  run,       ///< the stage is to run
  finished,  ///< it finished in an earlier run (or was reused from the parent)
  stop,      ///< a cancel ended the run before it
};

// Whether stage `i` runs: a pause asked for holds here first; a cancel ends the run.
Due stage_due(JobRun& run, int i, const std::string& name) {
  const StageRecord& record = run.manifest.stages[static_cast<std::size_t>(i)];
  if (finished_with_artifacts(record, run.dir)) {
    // Its artifacts are named again: a kill between this manifest's write and the observer's
    // record of the stage (the server's job store) would otherwise leave them unlisted.
    run.observer.on_stage({name, i, run.count, StageStatus::skipped, 0.0, record.artifacts,
                           !record.reused_from.empty() ? "reused from job " + record.reused_from
                                                       : "finished in an earlier run",
                           ""});
    return Due::finished;
  }
  // A stage boundary is a checkpoint too: a pause asked for during the last stage holds here.
  JobControl* control = run.options.control;
  if (control != nullptr && control->paused() && !control->cancelled()) {
    run.observer.on_pause(name, true);
    (void)control->wait_while_paused();
    run.observer.on_pause(name, false);
  }
  if (cancel_requested(run.options)) {
    end_run(run, JobOutcome::cancelled, "cancelled before stage '" + name + "'");
    return Due::stop;
  }
  return Due::run;
}

// The stage failed with `e` after `ms`: recorded, the run ended.
void stage_failed(JobRun& run, int i, const std::string& name, const StageContext& ctx,
                  const std::exception& e, double ms) {
  StageRecord& record = run.manifest.stages[static_cast<std::size_t>(i)];
  const std::string reason = failure_reason(e);
  record.status = StageState::failed;
  record.artifacts = ctx.written();
  record.ms = ms;
  record.error = reason;
  run.result.unfinished_artifacts = ctx.written();
  if (dynamic_cast<const ArmAlarm*>(&e) != nullptr) {
    run.manifest.alarm = e.what();
    run.result.alarm = e.what();
  }
  end_run(run, JobOutcome::failed, "stage '" + name + "': " + reason);
  run.observer.on_stage(
      {name, i, run.count, StageStatus::failed, ms, ctx.written(), reason, e.what()});
}

// Stage `i` (0: ingest) run, skipped when not applicable, or the run ended: false then.
bool run_stage(JobRun& run, int i) {
  StageRecord& record = run.manifest.stages[static_cast<std::size_t>(i)];
  const std::string name = record.name;
  const Due due = stage_due(run, i, name);
  if (due != Due::run) {
    return due == Due::finished;
  }
  Stage* stage = i == 0 ? nullptr : run.stages[static_cast<std::size_t>(i - 1)].get();
  JobDirectory& dir = run.dir;
  StageContext ctx(dir, run.observer, name, run.options.control);
  ctx.set_arm(run.options.arm.get());
  std::string reason;
  if (stage != nullptr && !stage->applicable(dir, reason)) {
    record = StageRecord::of(name, StageState::skipped);
    record.reason = reason;
    dir.write_json(kManifest, to_json(run.manifest));
    run.observer.on_stage({name, i, run.count, StageStatus::skipped, 0.0, {}, reason, ""});
    return true;
  }
  // A record left by an earlier run (failed, cancelled) says nothing about this one.
  record = StageRecord::of(name, StageState::running);
  record.started = now_iso8601();
  dir.write_json(kManifest, to_json(run.manifest));
  run.observer.on_stage({name, i, run.count, StageStatus::running, 0.0, {}, "", ""});
  const auto t0 = std::chrono::steady_clock::now();
  const auto since = [&] {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };
  const JobDirectory::IoTimes io0 = dir.io_times();
  try {
    // The stage's images are encoded and written beside its computing; it counts as finished
    // only once they are on disk.
    dir.set_write_behind(true);
    if (stage == nullptr) {
      write_ingest(run.loaded, ctx);
    } else {
      stage->run(ctx);
    }
    dir.finish_writes();
    dir.set_write_behind(false);
  } catch (const JobCancelled& e) {
    finish_writes_quietly(dir);
    // Stopped at a checkpoint inside the stage: nothing of it counts, a resumed run redoes it.
    record.status = StageState::cancelled;
    record.artifacts = ctx.written();
    run.result.unfinished_artifacts = ctx.written();
    end_run(run, JobOutcome::cancelled, e.what());
    return false;
  } catch (const std::exception& e) {
    finish_writes_quietly(dir);
    stage_failed(run, i, name, ctx, e, since());
    return false;
  }
  const double ms = since();
  record.status = StageState::succeeded;
  record.ms = ms;
  record.io_ms = io_spent(io0, dir.io_times());
  record.artifacts = ctx.written();
  if (!ctx.metrics_value().empty()) {
    record.metrics = ctx.metrics_value();
  }
  dir.write_json(kManifest, to_json(run.manifest));
  run.observer.on_stage({name, i, run.count, StageStatus::succeeded, ms, ctx.written(), "", ""});
  return true;
}

}  // namespace

JobResult run_job(const JobInputs& inputs, StageList& stages, const std::filesystem::path& out,
                  Observer& observer, const RunOptions& options) {
  // Everything that can refuse the job happens before the job directory is touched.
  const detail::LoadedInputs loaded = detail::load_inputs(inputs, options.limits);
  const nlohmann::json params = configure_stages(stages, inputs.params);
  check_image_size(stages, loaded.left.cols, loaded.left.rows);
  const std::string arm = options.arm ? options.arm->spec() : kModelArm;
  std::optional<detail::RerunPlan> rerun;
  if (options.parent) {
    rerun = detail::plan_rerun(*options.parent, loaded.description, params, arm, stages,
                               options.from_stage, options.parent_id);
  } else if (options.from_stage) {
    throw InputError("from_stage", "a stage to start from needs the job to rerun (parent)");
  }

  // One process per job directory: taken before the manifest is read, held until the job ends.
  const core::FolderLock lock = lock_job_dir(out);
  std::optional<Manifest> resumed =
      open_manifest(out, loaded.description, params, arm, options, observer);
  JobDirectory dir(out);
  Manifest manifest;
  if (resumed) {
    manifest = std::move(*resumed);
  } else {
    manifest = fresh_manifest(loaded.description, params, arm, stages);
    if (rerun) {
      start_from_parent(*rerun, loaded, dir, manifest, observer);
    }
  }
  manifest.state = ManifestState::running;
  manifest.error.clear();
  manifest.finished.clear();
  manifest.painted.reset();
  manifest.nothing_painted.clear();
  dir.write_json(kManifest, to_json(manifest));

  JobResult result;
  JobRun run{loaded, stages,   observer, options,
             dir,    manifest, result,   static_cast<int>(stages.size()) + 1};
  for (int i = 0; i < run.count; ++i) {
    if (!run_stage(run, i)) {
      return result;
    }
  }
  manifest.state = ManifestState::succeeded;
  manifest.finished = now_iso8601();
  result.nothing_painted = nothing_painted_reason(manifest);
  manifest.painted = result.nothing_painted.empty();
  manifest.nothing_painted = result.nothing_painted;
  dir.write_json(kManifest, to_json(manifest));
  result.manifest = manifest;
  result.outcome = JobOutcome::succeeded;
  return result;
}

std::string nothing_painted_reason(const Manifest& manifest) {
  const auto executed = [](const StageRecord& r) {
    return r.metrics.is_object() ? r.metrics.value("strokes_executed", 0) : 0;
  };
  const StageRecord* paint = manifest.stage("paint");
  // Strokes on the canvas: painted, whatever was skipped on the way (the background stage, when
  // the person's guidance marked the object).
  if (paint != nullptr && executed(*paint) > 0) {
    return "";
  }
  for (const auto& record : manifest.stages) {
    if (record.status == StageState::skipped) {
      return "stage '" + record.name + "' was skipped: " +
             (record.reason.empty() ? std::string("no reason recorded") : record.reason);
    }
  }
  if (paint == nullptr) {
    return "this job's stages do not include paint";
  }
  const int planned = paint->metrics.is_object() ? paint->metrics.value("strokes_planned", 0) : 0;
  if (planned > 0) {
    return "none of the " + std::to_string(planned) +
           " planned strokes was executed (see execution.json)";
  }
  return "the plan has no strokes (0 planned): the mask is too small for the brushes";
}

}  // namespace easel::pipeline
