#pragma once
// What both arms (simulated and real) do with canvas photos: keep the canvas source, the canvas
// camera when one is set, and the inbox of posted photos. Private to arm.cpp.

#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>

#include "easel/pipeline/arm.hpp"
#include "easel/pipeline/canvas_photos.hpp"
#include "easel/sim/sim_arm.hpp"

namespace easel::pipeline::detail {

class ArmCanvas {
 public:
  ArmCanvas(CanvasSource source, CanvasPhotoOptions options)
      : source_(source), inbox_(std::move(options)) {}

  [[nodiscard]] CanvasSource source() const {
    const std::lock_guard lock(mutex_);
    return source_;
  }
  [[nodiscard]] const CanvasPhotoOptions& options() const { return inbox_.options(); }
  [[nodiscard]] CanvasInbox* inbox() {
    return source() == CanvasSource::posted ? &inbox_ : nullptr;
  }
  void set_camera(std::unique_ptr<robot::Camera> camera) {
    if (!camera) throw std::invalid_argument("canvas camera: none given");
    const std::lock_guard lock(mutex_);
    camera_ = std::move(camera);
    source_ = CanvasSource::camera;
  }
  /// A photo from the canvas camera, located and rectified.
  [[nodiscard]] CanvasView photograph() {
    const std::lock_guard lock(mutex_);
    if (!camera_) throw std::logic_error("no canvas camera is set");
    return canvas_from_photo(camera_->capture().image, inbox_.photo_options()).view;
  }
  void set_colour_model(std::optional<perception::ColourModel> model) {
    inbox_.set_colour_model(std::move(model));
  }

 private:
  mutable std::mutex mutex_;  // guards source_ and camera_ (set from the server's start)
  CanvasSource source_;
  std::unique_ptr<robot::Camera> camera_;
  CanvasInbox inbox_;
};

/// Splits "canvas=<source>" off a spec's query ("sim?canvas=posted",
/// "ur://h?studio=s&canvas=none"): returns the spec without it and the source, when given.
struct SpecCanvas {
  std::string spec;
  std::optional<CanvasSource> source;
};
[[nodiscard]] SpecCanvas split_canvas_option(const std::string& spec);

/// A simulated arm's spec without its canvas option: "sim" (the bundled studio's arm), "sim?robot=
/// gantry" (the bundled gantry in the plotter studio, with that studio file's moves) or
/// "sim:<scene.json>", each with "?playback_rate=R". Throws std::invalid_argument naming what is
/// wrong (an unknown option or robot, a rate that is not a number >= 0, no scene file, robot= with
/// a scene file).
struct SimSpec {
  std::filesystem::path scene;
  sim::SimArmOptions options;
};
[[nodiscard]] SimSpec parse_sim_spec(const std::string& spec);

}  // namespace easel::pipeline::detail
