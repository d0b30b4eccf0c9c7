#pragma once
// The arm a job paints with. Without one (spec "model") the paint stage paints on the 2D paint
// model, as the digital twin; with one, it paints the plan on the arm and runs the feedback rounds
// on what the arm senses.
//
// make_arm is the one place that turns a configuration string into an arm, for `easel run --arm`
// and `easel serve --arm`:
//   model                  no arm (the 2D paint model)
//   sim                    the simulated studio, assets/studio/scene.json (find_resource)
//   sim:<scene.json>       the simulated studio of another scene file
//   ur://host[:d,s,r]?studio=<studio.json>
//                          a Universal Robots arm (robot::make_driver) in the studio the file
//                          describes (robot/studio_config.hpp); it cannot sense the canvas

#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "easel/planning/palette.hpp"
#include "easel/robot/arm_driver.hpp"

namespace easel::pipeline {

/// The canvas as the arm sees it: 8-bit BGR, row 0 at the canvas's top edge, x along its width.
struct CanvasView {
  cv::Mat bgr;
  double px_per_mm = 0.0;
};

class Arm {
 public:
  virtual ~Arm() = default;
  /// The spec it was made from: part of what makes a job the same job.
  [[nodiscard]] virtual std::string spec() const = 0;
  /// "sim" or "ur".
  [[nodiscard]] virtual std::string driver_name() const = 0;
  [[nodiscard]] virtual robot::ArmDriver& driver() = 0;
  /// False for an arm without a camera: the paint stage then paints the open-loop plan only.
  [[nodiscard]] virtual bool can_sense() const = 0;
  /// Throws std::logic_error when can_sense() is false.
  [[nodiscard]] virtual CanvasView sense_canvas() = 0;
  /// Before a job's first stroke: a fresh canvas and the job's paint colours where the arm can set
  /// them (the simulated pots); a real arm's pots and canvas are the user's business.
  virtual void begin_job(const planning::Palette& /*palette*/) {}
};

/// Throws std::invalid_argument naming the spec and what is wrong with it (unknown scheme, a scene
/// file that does not load, a malformed URI). Returns nullptr for "model". Connects the driver;
/// a failed connection throws std::runtime_error with the driver's message.
[[nodiscard]] std::shared_ptr<Arm> make_arm(const std::string& spec);

/// What make_arm accepts, for help texts.
[[nodiscard]] std::string arm_spec_help();

}  // namespace easel::pipeline
