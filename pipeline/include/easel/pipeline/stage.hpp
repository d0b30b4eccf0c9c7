#pragma once
// One step of a job. A stage reads named artifacts from the job directory, computes, and writes
// named artifacts back; it keeps nothing between runs, so a job can resume after any finished
// stage.
//
// A stage's parameters are the section of params.json named after it. `configure` reads and
// validates them into the stage's options struct (ParamReader) before anything runs, so a bad
// parameter refuses the whole job up front.

#include <atomic>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "easel/pipeline/job_control.hpp"
#include "easel/pipeline/job_directory.hpp"
#include "easel/pipeline/observer.hpp"

namespace easel::pipeline {

class Arm;  // arm.hpp

class StageContext {
 public:
  /// `control` (optional) is what checkpoint() consults.
  StageContext(JobDirectory& dir, Observer& observer, std::string stage,
               JobControl* control = nullptr)
      : dir_(dir), observer_(observer), stage_(std::move(stage)), control_(control) {}

  [[nodiscard]] JobDirectory& dir() { return dir_; }
  void progress(double fraction, const std::string& message = "") {
    observer_.on_progress(stage_, fraction, message);
  }
  void snapshot(const cv::Mat& bgr) { observer_.on_snapshot(stage_, bgr); }
  void log(LogLevel level, const std::string& message) { observer_.on_log(level, message); }

  /// A safe point to pause or stop, for long stages (e.g. between strokes): returns at once when
  /// the job is neither paused nor cancelled, blocks while it is paused (the observer hears
  /// on_pause), and throws JobCancelled when it is cancelled. Cheap enough to call per stroke.
  void checkpoint() {
    if (control_ == nullptr) {
      return;
    }
    if (control_->paused() && !control_->cancelled()) {
      observer_.on_pause(stage_, true);
      const bool go_on = control_->wait_while_paused();
      observer_.on_pause(stage_, false);
      if (!go_on) {
        throw JobCancelled("in stage '" + stage_ + "' while paused");
      }
    }
    if (control_->cancelled()) {
      throw JobCancelled("in stage '" + stage_ + "'");
    }
  }

  /// Non-blocking views of the job's control, for a stage that hands pause and cancel on to
  /// something that runs by itself (the arm): a cancel was asked for; a pause is
  /// pending (and no cancel).
  [[nodiscard]] bool cancel_requested() const {
    return control_ != nullptr && control_->cancelled();
  }
  [[nodiscard]] bool pause_requested() const {
    return control_ != nullptr && control_->paused() && !control_->cancelled();
  }
  /// The stage holds still for a pause outside checkpoint() (the arm is held between strokes) or
  /// goes on again: tells the observer, as checkpoint() does. Any thread of the stage may call it.
  void report_pause(bool paused) { observer_.on_pause(stage_, paused); }
  void arm_state(const ArmStateEvent& state) { observer_.on_arm_state(stage_, state); }
  void canvas_requested(const CanvasRequest& request) {
    observer_.on_canvas_requested(stage_, request);
  }
  void canvas_received(const CanvasReceipt* receipt) {
    observer_.on_canvas_received(stage_, receipt);
  }

  /// Writes an artifact and records it as this stage's output.
  void write_image(const std::string& name, const cv::Mat& image) {
    dir_.write_image(name, image);
    written_.push_back(name);
  }
  /// `encoded` is `image` already in the name's format (JobDirectory::write_image).
  void write_image(const std::string& name, const cv::Mat& image, std::string encoded) {
    dir_.write_image(name, image, std::move(encoded));
    written_.push_back(name);
  }
  void write_json(const std::string& name, const nlohmann::json& value) {
    dir_.write_json(name, value);
    written_.push_back(name);
  }
  void write_text(const std::string& name, const std::string& text) {
    dir_.write_text(name, text);
    written_.push_back(name);
  }
  /// The arm the job paints with (RunOptions::arm); null for the 2D paint model.
  [[nodiscard]] Arm* arm() const { return arm_; }
  void set_arm(Arm* arm) { arm_ = arm; }

  /// Metrics the stage wants in the manifest (e.g. invalid-disparity share, strokes planned).
  nlohmann::json& metrics() { return metrics_; }

  [[nodiscard]] const std::vector<std::string>& written() const { return written_; }
  [[nodiscard]] const nlohmann::json& metrics_value() const { return metrics_; }

 private:
  JobDirectory& dir_;
  Observer& observer_;
  std::string stage_;
  Arm* arm_ = nullptr;
  JobControl* control_;
  std::vector<std::string> written_;
  nlohmann::json metrics_ = nlohmann::json::object();
};

class Stage {
 public:
  virtual ~Stage() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  /// Reads this stage's section of params.json (null when absent), validates it and keeps the
  /// options. Returns the parameters with defaults filled in. Throws ParamError naming the field.
  virtual nlohmann::json configure(const nlohmann::json& section) = 0;
  /// Refuses, before the job is accepted, a stereo pair of this size that the configured stage
  /// cannot work on: throws InputError naming the input. Called after configure().
  virtual void check_image_size(int /*width*/, int /*height*/) const {}
  /// Whether the stage has what it needs in this job (e.g. background images); a stage that returns
  /// false is recorded as skipped with `reason`.
  [[nodiscard]] virtual bool applicable(const JobDirectory& /*dir*/,
                                        std::string& /*reason*/) const {
    return true;
  }
  /// Throws (anything) on failure; the message becomes the job's error.
  virtual void run(StageContext& ctx) = 0;
  /// What the stage reads besides its own parameters and the artifacts of the stages before it,
  /// so that a rerun (RunOptions::parent) knows which change it must redo: the person's guidance
  /// (JobInputs::guidance), or the arm (RunOptions::arm).
  [[nodiscard]] virtual bool reads_guidance() const { return false; }
  [[nodiscard]] virtual bool reads_arm() const { return false; }
};

using StageList = std::vector<std::unique_ptr<Stage>>;

}  // namespace easel::pipeline
