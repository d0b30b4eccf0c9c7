#include "easel/pipeline/arm.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <utility>

#include "arm_canvas.hpp"
#include "easel/core/query.hpp"
#include "easel/pipeline/resources.hpp"
#include "easel/robot/make_driver.hpp"
#include "easel/robot/studio_config.hpp"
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

// A studio whose canvas corners, pots or water cup the arm cannot reach is refused when the arm
// is made (before any job's perception), in one line; a plan's own strokes are still checked
// before they run.
void refuse_an_unreachable_studio(const sim::Studio& studio) {
  const sim::ReachabilityReport r = studio.check_workspace();
  if (r.ok()) {
    return;
  }
  static constexpr std::array<const char*, 4> kCorners = {"top-left", "top-right", "bottom-right",
                                                          "bottom-left"};
  std::string what;
  for (const int k : r.unreachable_strokes) {
    what += what.empty() ? "canvas corners " : ", ";
    what += kCorners.at(static_cast<std::size_t>(k));
  }
  for (const int colour : r.unreachable_pots) {
    what += (what.empty() ? "" : "; ") + std::string("the pot of colour ") + std::to_string(colour);
  }
  if (r.water_cup_unreachable) {
    what += (what.empty() ? "" : "; ") + std::string("the water cup");
  }
  throw std::invalid_argument("the arm cannot reach its studio: " + what +
                              " (move them nearer the arm's base, or the arm)");
}

class SimulatedArm final : public Arm, public SessionRecording {
 public:
  SimulatedArm(std::string spec, const std::filesystem::path& scene_file,
               const sim::SimArmOptions& options, CanvasSource source)
      : spec_(std::move(spec)),
        options_(options),
        arm_(sim::SimArm::from_scene_file(scene_file, options)),
        driver_(*this),
        canvas_(source, photo_options(*arm_)) {
    refuse_an_unreachable_studio(arm_->studio());
  }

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
  [[nodiscard]] CanvasSource canvas_source() const override { return canvas_.source(); }
  [[nodiscard]] CanvasView sense_canvas() override {
    switch (canvas_.source()) {
      case CanvasSource::rendered: {
        sim::SimArm& arm = current();
        return {arm.sense_canvas(), arm.canvas_px_per_mm()};
      }
      case CanvasSource::camera:
        return canvas_.photograph();
      default:
        throw std::logic_error("arm '" + spec_ + "' takes its canvas from posted photos");
    }
  }
  [[nodiscard]] CanvasInbox* canvas_inbox() override { return canvas_.inbox(); }
  void set_canvas_camera(std::unique_ptr<robot::Camera> camera) override {
    canvas_.set_camera(std::move(camera));
  }
  void set_canvas_colour_model(std::optional<perception::ColourModel> model) override {
    canvas_.set_colour_model(std::move(model));
  }
  [[nodiscard]] std::optional<cv::Mat> simulated_canvas() const override {
    return current().canvas_truth();
  }
  [[nodiscard]] const CanvasPhotoOptions& canvas_photo_options() const override {
    return canvas_.options();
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
      auto bigger =
          std::make_unique<sim::SimArm>(sim::with_pots_for_colours(scene, colours), options_);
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
  sim::SimArmOptions options_;
  mutable std::mutex mutex_;  // guards arm_ against begin_job swapping it
  std::unique_ptr<sim::SimArm> arm_;
  std::vector<std::unique_ptr<sim::SimArm>> retired_;
  RecordingDriver driver_;
  std::vector<Eigen::Vector3d> palette_;
  std::unique_ptr<sim::SessionRecorder> recorder_;
  double record_start_s_ = 0.0;
  detail::ArmCanvas canvas_;

  // Photos are rectified at the resolution the simulator senses at, so both sources give the
  // feedback loop the same grid.
  static CanvasPhotoOptions photo_options(const sim::SimArm& arm) {
    CanvasPhotoOptions o;
    o.layout = sim::canvas_marker_layout(arm.studio().scene());
    o.px_per_mm = arm.canvas_px_per_mm();
    return o;
  }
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
  RealArm(std::string spec, std::string name, std::unique_ptr<robot::ArmDriver> driver,
          CanvasSource source, CanvasPhotoOptions options)
      : spec_(std::move(spec)),
        name_(std::move(name)),
        driver_(std::move(driver)),
        canvas_(source, std::move(options)) {}
  [[nodiscard]] std::string spec() const override { return spec_; }
  [[nodiscard]] std::string driver_name() const override { return name_; }
  [[nodiscard]] robot::ArmDriver& driver() override { return *driver_; }
  [[nodiscard]] CanvasSource canvas_source() const override { return canvas_.source(); }
  [[nodiscard]] CanvasView sense_canvas() override {
    if (canvas_.source() != CanvasSource::camera) {
      throw std::logic_error("arm '" + spec_ + "' has no camera to sense the canvas");
    }
    return canvas_.photograph();
  }
  [[nodiscard]] CanvasInbox* canvas_inbox() override { return canvas_.inbox(); }
  void set_canvas_camera(std::unique_ptr<robot::Camera> camera) override {
    canvas_.set_camera(std::move(camera));
  }
  void set_canvas_colour_model(std::optional<perception::ColourModel> model) override {
    canvas_.set_colour_model(std::move(model));
  }
  [[nodiscard]] const CanvasPhotoOptions& canvas_photo_options() const override {
    return canvas_.options();
  }

 private:
  std::string spec_;
  std::string name_;
  std::unique_ptr<robot::ArmDriver> driver_;
  detail::ArmCanvas canvas_;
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

void Arm::set_canvas_camera(std::unique_ptr<robot::Camera> /*camera*/) {
  throw std::logic_error("arm '" + spec() + "' takes no canvas camera");
}

void Arm::set_canvas_colour_model(std::optional<perception::ColourModel> model) {
  if (model) model->validate();
}

const CanvasPhotoOptions& Arm::canvas_photo_options() const {
  static const CanvasPhotoOptions defaults;
  return defaults;
}

namespace detail {

SpecCanvas split_canvas_option(const std::string& spec) {
  const auto q = spec.find('?');
  if (q == std::string::npos) return {spec, std::nullopt};
  SpecCanvas out{spec.substr(0, q), std::nullopt};
  std::string rest;  // the other items, as written, for the arm's own URI parser
  for (const auto& item : core::parse_query(std::string_view(spec).substr(q + 1))) {
    if (item.key == "canvas") {
      if (out.source) throw std::invalid_argument("canvas= is given twice");
      out.source = canvas_source_from_string(item.value.value_or(""));
    } else {
      if (!rest.empty()) rest.push_back('&');
      rest.append(item.raw);
    }
  }
  if (!rest.empty()) {
    out.spec.push_back('?');
    out.spec.append(rest);
  }
  return out;
}

namespace {

// The bundled simulated machines: the studio's 6-axis arm, or the 3-axis gantry of the plotter
// studio (docs/robot.md) with that studio file's moves, the file a real GRBL gantry paints with:
// one set of clearances, dips and speeds for both.
void use_bundled_robot(SimSpec& out, const std::string& name) {
  if (name == "arm") {
    out.scene = find_resource("assets/studio/scene.json");
  } else if (name == "gantry") {
    out.scene = find_resource("assets/gantry/scene.json");
    const robot::StudioConfig plotter =
        robot::load_studio_file(find_resource("assets/grbl/plotter-studio.json"));
    out.options.studio.moves = static_cast<const robot::StudioMoves&>(plotter.layout);
  } else {
    throw std::invalid_argument("robot='" + name +
                                "' is not a bundled simulated machine (arm or gantry)");
  }
}

double playback_rate(const std::string& value) {
  const auto rate = core::parse_number<double>(value);
  if (!rate || !std::isfinite(*rate) || *rate < 0.0) {
    throw std::invalid_argument("playback_rate='" + value +
                                "' must be a number >= 0 (simulated seconds per wall-clock "
                                "second; 0 = as fast as the machine allows)");
  }
  return *rate;
}

}  // namespace

SimSpec parse_sim_spec(const std::string& spec) {
  const auto [head, query] = core::split_query(spec);
  SimSpec out;
  std::optional<std::string> bundled;  // robot=
  for (const auto& [key, value] : core::parse_query_map(query)) {
    if (key == "playback_rate") {
      out.options.studio.playback_rate = playback_rate(value);
    } else if (key == "robot") {
      bundled = value;
    } else {
      throw std::invalid_argument("'" + key +
                                  "' is not an option of a simulated arm (it takes canvas=, "
                                  "playback_rate= and, without a scene file, robot=)");
    }
  }
  if (head == "sim") {
    use_bundled_robot(out, bundled.value_or("arm"));
    return out;
  }
  if (bundled) {
    throw std::invalid_argument(
        "robot= picks a bundled studio; a scene file (sim:<scene.json>) names its own robot");
  }
  out.scene = std::string(head.substr(4));
  if (out.scene.empty()) {
    throw std::invalid_argument("the scene file is missing");
  }
  return out;
}

}  // namespace detail

std::string arm_spec_help() {
  return "model (the 2D paint model, no arm), sim (the default simulated studio: a 6-axis "
         "arm; sim?robot=gantry: a 3-axis gantry in the plotter studio), "
         "sim:<scene.json> (either with ?playback_rate=R: R simulated seconds per wall-clock "
         "second, 1 = as a real arm would take), or "
         "ur://host[:dashboard,secondary,rtde]?studio=<studio.json> "
         "(a Universal Robots arm in the studio that file describes; make one with "
         "`easel arm calibrate-canvas`), grbl+tcp://host:port?studio=<studio.json> or "
         "grbl:///dev/ttyUSB0?studio=<studio.json> (a GRBL plotter or gantry); each takes "
         "?canvas=<source> (sim: rendered or posted, ur and grbl: posted or none)";
}

std::shared_ptr<Arm> make_arm(const std::string& full_spec) {
  if (full_spec == "model") return nullptr;
  detail::SpecCanvas split;
  try {
    split = detail::split_canvas_option(full_spec);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("arm '" + full_spec + "': " + e.what());
  }
  const std::string& spec = split.spec;
  if (spec == "sim" || spec.rfind("sim?", 0) == 0 || spec.rfind("sim:", 0) == 0) {
    detail::SimSpec sim;
    try {
      sim = detail::parse_sim_spec(spec);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("arm '" + full_spec + "': " + e.what());
    }
    const CanvasSource source = split.source.value_or(CanvasSource::rendered);
    if (source != CanvasSource::rendered && source != CanvasSource::posted) {
      throw std::invalid_argument("arm '" + full_spec +
                                  "': a simulated arm takes canvas=rendered or canvas=posted");
    }
    try {
      return connected(std::make_shared<SimulatedArm>(full_spec, sim.scene, sim.options, source));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("arm '" + spec + "': " + e.what());
    } catch (const std::runtime_error& e) {
      throw std::invalid_argument("arm '" + spec + "': " + e.what());
    }
  }
  if (spec.rfind("ur://", 0) == 0 || spec.rfind("grbl://", 0) == 0 ||
      spec.rfind("grbl+tcp://", 0) == 0) {
    // A real arm never paints in a guessed studio: the canvas, pots and water must be measured.
    const robot::ArmUri uri = robot::parse_arm_uri(spec);
    const std::string& studio_file = uri.studio_file;
    if (studio_file.empty()) {
      throw std::invalid_argument("arm '" + full_spec +
                                  "': a real arm needs its studio file: add ?studio=<studio.json> "
                                  "(written by `easel arm calibrate-canvas`)");
    }
    const CanvasSource source = split.source.value_or(CanvasSource::posted);
    if (source != CanvasSource::posted && source != CanvasSource::none) {
      throw std::invalid_argument("arm '" + full_spec +
                                  "': a real arm takes canvas=posted or canvas=none (a canvas "
                                  "camera is given with --canvas-camera)");
    }
    auto driver = robot::make_driver(spec);  // throws invalid_argument naming the URI or file
    CanvasPhotoOptions photos;
    const robot::StudioLayout layout = robot::load_studio_file(studio_file).layout;
    if (layout.canvas_width_mm > 0.0 && layout.canvas_height_mm > 0.0) {
      photos.layout.canvas_width_mm = layout.canvas_width_mm;
      photos.layout.canvas_height_mm = layout.canvas_height_mm;
    }
    return connected(std::make_shared<RealArm>(full_spec, uri.scheme == "ur" ? "ur" : "grbl",
                                               std::move(driver), source, std::move(photos)));
  }
  throw std::invalid_argument("arm '" + full_spec + "': expected " + arm_spec_help());
}

}  // namespace easel::pipeline
