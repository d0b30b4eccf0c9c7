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
//                          describes (robot/studio_config.hpp)
//   grbl+tcp://host:port?studio=<studio.json>, grbl:///dev/ttyUSB0?studio=<studio.json>
//                          a GRBL 1.1 plotter or gantry (robot/grbl_driver.hpp), the same way
// Each takes `canvas=<source>` among its query options (canvas_photos.hpp): where the feedback
// rounds get the canvas. sim: `rendered` (default: the simulator's canvas camera) or `posted`;
// ur and grbl: `posted` (default: the job awaits a photo after each round, POST
// /v1/jobs/{id}/canvas) or `none` (the open-loop plan only). set_canvas_camera() makes it `camera`.

#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "easel/pipeline/canvas_photos.hpp"
#include "easel/planning/palette.hpp"
#include "easel/robot/arm_driver.hpp"
#include "easel/robot/camera.hpp"

namespace easel::pipeline {

class Arm {
 public:
  virtual ~Arm() = default;
  /// The spec it was made from: part of what makes a job the same job.
  [[nodiscard]] virtual std::string spec() const = 0;
  /// "sim", "ur" or "grbl".
  [[nodiscard]] virtual std::string driver_name() const = 0;
  [[nodiscard]] virtual robot::ArmDriver& driver() = 0;
  /// Where the feedback rounds get the canvas from.
  [[nodiscard]] virtual CanvasSource canvas_source() const = 0;
  /// False when the canvas comes from nowhere: the paint stage then paints the open-loop plan only.
  [[nodiscard]] bool can_sense() const { return canvas_source() != CanvasSource::none; }
  /// The canvas now, for `rendered` and `camera`: a camera photo goes through canvas_from_photo.
  /// Throws std::logic_error for `none` and `posted` (the photos come through canvas_inbox()),
  /// perception::CanvasNotFound when the camera's photo shows no markers, robot::CameraError.
  [[nodiscard]] virtual CanvasView sense_canvas() = 0;
  /// For `posted`: where the server hands the photos to the waiting job; null otherwise.
  [[nodiscard]] virtual CanvasInbox* canvas_inbox() { return nullptr; }
  /// Photographs the canvas with `camera` from now on (canvas_source() becomes `camera`). Throws
  /// std::invalid_argument for a null camera, std::logic_error for an arm that takes none.
  virtual void set_canvas_camera(std::unique_ptr<robot::Camera> camera);
  /// Colour-corrects the canvas photos (camera or posted) located from now on with a ColorChecker
  /// calibration's model, so they are compared with the target in the same colour space; none =
  /// the markers' white/black correction alone. Thread-safe. Ignored by an arm without photos
  /// (the simulator's rendered canvas has no camera colour cast). Throws std::invalid_argument for
  /// a bad model.
  virtual void set_canvas_colour_model(std::optional<perception::ColourModel> model);
  /// The markers around the canvas (its size from the scene or studio file) and the resolution
  /// photos are rectified at.
  [[nodiscard]] virtual const CanvasPhotoOptions& canvas_photo_options() const;
  /// A simulated arm's own canvas (the ground truth its camera photographs); none for a real arm.
  [[nodiscard]] virtual std::optional<cv::Mat> simulated_canvas() const { return std::nullopt; }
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
