#include "easel/pipeline/arm.hpp"

#include <algorithm>
#include <mutex>
#include <stdexcept>
#include <utility>

#include "easel/pipeline/resources.hpp"
#include "easel/robot/make_driver.hpp"
#include "easel/sim/pot_layout.hpp"
#include "easel/sim/recording.hpp"
#include "easel/sim/sim_arm.hpp"
#include "session_recording.hpp"

namespace easel::pipeline {
namespace {

class SimulatedArm;

// The driver the pipeline sees: the current SimArm, plus the session recorder fed from inside
// execute() (the recorder needs the trajectory for each stroke's colour and width).
class RecordingDriver final : public robot::ArmDriver {
 public:
  explicit RecordingDriver(SimulatedArm& owner) : owner_(owner) {}
  robot::Status connect() override;
  void disconnect() override;
  [[nodiscard]] robot::Capabilities capabilities() const override;
  robot::ExecutionResult execute(const planning::Trajectory& trajectory,
                                 const robot::ExecuteCallbacks& callbacks) override;
  robot::Status pause() override;
  robot::Status resume() override;
  robot::Status stop() override;
  [[nodiscard]] robot::ArmState state() const override;

 private:
  SimulatedArm& owner_;
};

class SimulatedArm final : public Arm, public SessionRecording {
 public:
  SimulatedArm(std::string spec, const std::filesystem::path& scene_file)
      : spec_(std::move(spec)), arm_(sim::SimArm::from_scene_file(scene_file)), driver_(*this) {}

  [[nodiscard]] std::string spec() const override { return spec_; }
  [[nodiscard]] std::string driver_name() const override { return "sim"; }
  [[nodiscard]] robot::ArmDriver& driver() override { return driver_; }

  void start_recording() override {
    sim::SimArm& arm = current();
    recorder_ = std::make_unique<sim::SessionRecorder>(arm.studio().scene(), arm.studio().arm());
    // The studio's clock runs on across jobs; the recording starts at 0.
    record_start_s_ = arm.studio().state().time_s;
  }
  [[nodiscard]] std::vector<std::uint8_t> finish_recording() override {
    if (!recorder_) return {};
    // The recording replays the studio as simulated, so its canvas is the simulator's own (a
    // camera view could also fail to find the markers and lose the whole recording).
    recorder_->set_canvas_image(current().canvas_truth());
    std::vector<std::uint8_t> bytes = recorder_->to_glb_bytes();
    recorder_.reset();
    return bytes;
  }

  robot::ExecutionResult execute_recorded(const planning::Trajectory& trajectory,
                                          const robot::ExecuteCallbacks& callbacks) {
    sim::SimArm& arm = current();
    if (!recorder_) return arm.execute(trajectory, callbacks);
    const sim::ExecutionCallbacks feed = sim::recorder_callbacks(*recorder_, trajectory, palette_);
    const double start = record_start_s_;
    arm.set_observers({[feed, start](const sim::StudioState& s) {
                         sim::StudioState shifted = s;
                         shifted.time_s = std::max(0.0, s.time_s - start);
                         feed.on_state(shifted);
                       },
                       feed.on_motion_done});
    robot::ExecutionResult result = arm.execute(trajectory, callbacks);
    arm.set_observers({});
    return result;
  }
  sim::SimArm& current() {
    const std::lock_guard lock(mutex_);
    return *arm_;
  }
  [[nodiscard]] const sim::SimArm& current() const {
    const std::lock_guard lock(mutex_);
    return *arm_;
  }
  [[nodiscard]] bool can_sense() const override { return true; }
  [[nodiscard]] CanvasView sense_canvas() override {
    sim::SimArm& arm = current();
    return {arm.sense_canvas(), arm.canvas_px_per_mm()};
  }
  void begin_job(const planning::Palette& palette) override {
    // A pot per colour: a job with more colours than the scene gets more rows of pots.
    const int colours = static_cast<int>(palette.size());
    const sim::Scene& scene = current().studio().scene();
    const bool enough =
        std::all_of(palette.begin(), palette.end(), [&, c = 0](const auto&) mutable {
          const int colour = c++;
          return std::any_of(scene.paint_pots.begin(), scene.paint_pots.end(),
                             [&](const sim::PaintPot& p) { return p.colour == colour; });
        });
    if (!enough) {
      auto bigger = std::make_unique<sim::SimArm>(sim::with_pots_for_colours(scene, colours));
      (void)bigger->connect();
      // Another thread (the server's /v1/robot) may still hold the old driver: keep it alive.
      const std::lock_guard lock(mutex_);
      retired_.push_back(std::move(arm_));
      arm_ = std::move(bigger);
    }
    current().clear_canvas();
    std::vector<Eigen::Vector3d> rgb;
    for (const auto& c : palette)
      rgb.emplace_back(c.srgb[0] / 255.0, c.srgb[1] / 255.0, c.srgb[2] / 255.0);
    palette_ = rgb;
    current().set_palette(std::move(rgb));
  }

 private:
  std::string spec_;
  mutable std::mutex mutex_;  // guards arm_ against begin_job swapping it
  std::unique_ptr<sim::SimArm> arm_;
  std::vector<std::unique_ptr<sim::SimArm>> retired_;
  RecordingDriver driver_;
  std::vector<Eigen::Vector3d> palette_;
  std::unique_ptr<sim::SessionRecorder> recorder_;
  double record_start_s_ = 0.0;
};

robot::Status RecordingDriver::connect() {
  return owner_.current().connect();
}
void RecordingDriver::disconnect() {
  owner_.current().disconnect();
}
robot::Capabilities RecordingDriver::capabilities() const {
  return std::as_const(owner_).current().capabilities();
}
robot::ExecutionResult RecordingDriver::execute(const planning::Trajectory& trajectory,
                                                const robot::ExecuteCallbacks& callbacks) {
  return owner_.execute_recorded(trajectory, callbacks);
}
robot::Status RecordingDriver::pause() {
  return owner_.current().pause();
}
robot::Status RecordingDriver::resume() {
  return owner_.current().resume();
}
robot::Status RecordingDriver::stop() {
  return owner_.current().stop();
}
robot::ArmState RecordingDriver::state() const {
  return std::as_const(owner_).current().state();
}

class RealArm final : public Arm {
 public:
  RealArm(std::string spec, std::string name, std::unique_ptr<robot::ArmDriver> driver)
      : spec_(std::move(spec)), name_(std::move(name)), driver_(std::move(driver)) {}
  [[nodiscard]] std::string spec() const override { return spec_; }
  [[nodiscard]] std::string driver_name() const override { return name_; }
  [[nodiscard]] robot::ArmDriver& driver() override { return *driver_; }
  [[nodiscard]] bool can_sense() const override { return false; }
  [[nodiscard]] CanvasView sense_canvas() override {
    throw std::logic_error("arm '" + spec_ + "' has no camera to sense the canvas");
  }

 private:
  std::string spec_;
  std::string name_;
  std::unique_ptr<robot::ArmDriver> driver_;
};

std::shared_ptr<Arm> connected(std::shared_ptr<Arm> arm) {
  const robot::Status s = arm->driver().connect();
  if (!s.ok()) {
    throw std::runtime_error("arm '" + arm->spec() + "': " + robot::to_string(s.code) + ": " +
                             s.message);
  }
  return arm;
}

}  // namespace

std::string arm_spec_help() {
  return "model (the 2D paint model, no arm), sim (the default simulated studio), "
         "sim:<scene.json>, or ur://host[:dashboard,secondary,rtde]?studio=<studio.json> "
         "(a Universal Robots arm in the studio that file describes; make one with "
         "`easel arm calibrate-canvas`)";
}

std::shared_ptr<Arm> make_arm(const std::string& spec) {
  if (spec == "model") return nullptr;
  if (spec == "sim" || spec.rfind("sim:", 0) == 0) {
    std::filesystem::path scene;
    if (spec == "sim") {
      scene = find_resource("assets/studio/scene.json");
    } else {
      scene = spec.substr(4);
      if (scene.empty()) throw std::invalid_argument("arm 'sim:': the scene file is missing");
    }
    try {
      return connected(std::make_shared<SimulatedArm>(spec, scene));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("arm '" + spec + "': " + e.what());
    } catch (const std::runtime_error& e) {
      throw std::invalid_argument("arm '" + spec + "': " + e.what());
    }
  }
  if (spec.rfind("ur://", 0) == 0) {
    // A real arm never paints in a guessed studio: the canvas, pots and water must be measured.
    if (robot::parse_arm_uri(spec).studio_file.empty()) {
      throw std::invalid_argument("arm '" + spec +
                                  "': a real arm needs its studio file: add ?studio=<studio.json> "
                                  "(written by `easel arm calibrate-canvas`)");
    }
    auto driver = robot::make_driver(spec);  // throws invalid_argument naming the URI or file
    return connected(std::make_shared<RealArm>(spec, "ur", std::move(driver)));
  }
  throw std::invalid_argument("arm '" + spec + "': expected " + arm_spec_help());
}

}  // namespace easel::pipeline
