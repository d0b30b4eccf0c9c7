#include "easel/pipeline/arm.hpp"

#include <algorithm>
#include <mutex>
#include <stdexcept>

#include "easel/pipeline/resources.hpp"
#include "easel/robot/make_driver.hpp"
#include "easel/sim/pot_layout.hpp"
#include "easel/sim/sim_arm.hpp"

namespace easel::pipeline {
namespace {

class SimulatedArm final : public Arm {
 public:
  SimulatedArm(std::string spec, const std::filesystem::path& scene_file)
      : spec_(std::move(spec)), arm_(sim::SimArm::from_scene_file(scene_file)) {}

  [[nodiscard]] std::string spec() const override { return spec_; }
  [[nodiscard]] std::string driver_name() const override { return "sim"; }
  [[nodiscard]] robot::ArmDriver& driver() override { return current(); }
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
    current().set_palette(std::move(rgb));
  }

 private:
  sim::SimArm& current() {
    const std::lock_guard lock(mutex_);
    return *arm_;
  }

  std::string spec_;
  std::mutex mutex_;  // guards arm_ against begin_job swapping it
  std::unique_ptr<sim::SimArm> arm_;
  std::vector<std::unique_ptr<sim::SimArm>> retired_;
};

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
         "sim:<scene.json>, or ur://host[:dashboard,secondary,rtde]";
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
    auto driver = robot::make_driver(spec);  // throws invalid_argument naming the URI
    return connected(std::make_shared<RealArm>(spec, "ur", std::move(driver)));
  }
  throw std::invalid_argument("arm '" + spec + "': expected " + arm_spec_help());
}

}  // namespace easel::pipeline
