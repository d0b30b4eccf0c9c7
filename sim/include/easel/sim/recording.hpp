#pragma once
// A painting session as a glTF 2.0 binary (`recording.glb`): the studio's arm, table, canvas, paint
// pots and water cup as meshes, the arm's link transforms animated over time, and every executed
// stroke as a flat ribbon on the canvas that appears when it was painted. Opens in three.js
// (GLTFLoader + AnimationMixer), Blender and any glTF viewer.
//
// Conventions a viewer may rely on (format "easel-recording/1"):
// - Units metres, +Y up (the studio's z-up world is turned by the top-level nodes' rotation).
// - The scene's top-level nodes are `studio` (arm, table, canvas, pots, cup) and `strokes`.
// - `strokes` has one child `stroke_<i>` per recorded stroke, i = 0, 1, ... in painting order; each
//   has a STEP scale animation from 0 to 1 at the time it was painted (static scale 1, so a viewer
//   that ignores animation shows the finished picture).
// - One animation, named `session`, holds every channel; time in seconds.
// - `asset.extras.easel = {"format": "easel-recording/1", "strokes_executed": N, "duration_s": T}`.
// - Arm link nodes are `link_<urdf link name>`, each visual a child `visual_<link>_<k>`; stroke
// nodes
//   carry `extras` {"planned_stroke", "width_mm"}. When a canvas image is set, node
//   `canvas_image` (under `studio/canvas`: a textured quad just above the strokes) appears at the
//   end of the session.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "easel/planning/trajectory.hpp"
#include "easel/sim/arm.hpp"
#include "easel/sim/scene.hpp"
#include "easel/sim/shape_mesh.hpp"
#include "easel/sim/studio.hpp"

namespace easel::sim {

struct RecorderOptions {
  /// The link animation has at least this many keys per second while the arm moves: longer gaps
  /// between recorded states are filled by interpolating the joints (then forward kinematics), so
  /// the viewer's linear TRS interpolation follows the arm's real path. 0 keeps the states as
  /// given.
  double sample_hz = 30.0;
  /// Consecutive states whose joints all differ by less than this (rad or m) are one state: a
  /// still arm costs two keys, not one per callback.
  double still_tolerance = 1e-7;
  /// Height of the stroke ribbons above the canvas surface (they would z-fight on it).
  double stroke_lift_mm = 0.3;
  /// Stroke polylines are simplified (Douglas-Peucker) to this deviation before meshing; the
  /// studio's contact paths hold one point per physics step.
  double stroke_simplify_mm = 0.05;
  /// Height of the final canvas image quad (set_canvas_image) above the surface; above the strokes.
  double canvas_image_lift_mm = 0.6;
  TessellationOptions tessellation;
  /// Table, pots, cup (the arm and the canvas are always recorded).
  bool include_props = true;
  /// When the arm was loaded without its visual meshes (the Studio loads only what physics needs),
  /// the recorder reloads the scene's URDF visuals with these options.
  RobotLoadOptions visual_load;
};

/// One stroke as painted, in the canvas frame (planning convention, mm; z is ignored: the ribbon
/// lies on the surface).
struct RecordedStroke {
  double time_s = 0.0;
  std::vector<planning::ToolPoint> path_mm;
  double width_mm = 0.0;
  /// The footprint's radius at each path point, as the studio measured it (the brush presses in
  /// and lifts at the ends); empty: width_mm / 2 all along.
  std::vector<double> radius_mm;
  Eigen::Vector3d rgb = Eigen::Vector3d::Zero();  ///< linear 0..1
  int planned_stroke = -1;                        ///< the trajectory's stroke index, if known
};

class SessionRecorder {
 public:
  /// Copies what it needs from the scene and arm (meshes included; visual meshes the arm was loaded
  /// without are read from the scene's URDF). Throws std::invalid_argument for bad options (naming
  /// the field) or a mesh that cannot be loaded.
  SessionRecorder(const Scene& scene, const Arm& arm, RecorderOptions options = {});

  /// Records the arm's joints (chain order, like StudioState::joints) at time t_s. Times must not
  /// decrease; a state at the same time as the previous one replaces it. Throws
  /// std::invalid_argument for a wrong joint count, non-finite values or a time going back.
  void add_state(double t_s, const Eigen::VectorXd& joints_chain_order);

  /// Records a stroke that appears at t_s; returns its index i (node `stroke_<i>`). Strokes must
  /// come in painting order (non-decreasing times). Throws std::invalid_argument for an empty or
  /// non-finite path, width <= 0, rgb outside [0, 1] or a time going back.
  int add_stroke(double t_s, std::vector<planning::ToolPoint> canvas_polyline_mm, double width_mm,
                 const Eigen::Vector3d& rgb, int planned_stroke = -1);
  int add_stroke(RecordedStroke stroke);

  /// The finished canvas (BGR, 8-bit, 1 or 3 channels), embedded as a PNG texture. Throws
  /// std::invalid_argument for an empty image or another type.
  void set_canvas_image(const cv::Mat& bgr);

  [[nodiscard]] int state_count() const { return static_cast<int>(states_.size()); }
  [[nodiscard]] int stroke_count() const { return static_cast<int>(strokes_.size()); }
  [[nodiscard]] const std::vector<RecordedStroke>& strokes() const { return strokes_; }
  /// The last state's time (0 before the first), and the session length: last state or stroke.
  [[nodiscard]] double last_state_time_s() const;
  [[nodiscard]] double duration_s() const;
  [[nodiscard]] const Scene& scene() const { return scene_; }
  [[nodiscard]] const Arm& arm() const { return arm_; }

  /// The GLB. Throws std::invalid_argument when no state was recorded (the arm pose is unknown).
  [[nodiscard]] std::vector<std::uint8_t> to_glb_bytes() const;
  /// Writes the GLB atomically (a temporary file renamed into place). Throws std::runtime_error
  /// naming the path on I/O failure.
  void write_glb(const std::filesystem::path& path) const;

 private:
  struct State {
    double t = 0.0;
    Eigen::VectorXd q;
  };
  Scene scene_;
  Arm arm_;
  RecorderOptions options_;
  std::vector<State> states_;
  std::vector<RecordedStroke> strokes_;
  std::vector<std::uint8_t> canvas_png_;
  // Loaded once, so a missing prop mesh fails at construction rather than at the end of a session.
  TriangleMesh table_mesh_;
  TriangleMesh pot_mesh_;
  TriangleMesh cup_mesh_;
};

/// Callbacks for Studio::execute that feed `recorder`: every on_state becomes a state, and every
/// paint motion that counts as executed (completed, brush on the canvas for at least half of it,
/// the studio's rule) becomes a stroke along its contact path, as wide as the mean footprint seen
/// in its states, in `palette[colour]` (empty palette: the scene's pot colours), at the time of the
/// latest state. `next` is called after the recorder, so a caller keeps its own callbacks. The
/// recorder and the trajectory must outlive the returned callbacks.
[[nodiscard]] ExecutionCallbacks recorder_callbacks(SessionRecorder& recorder,
                                                    const planning::Trajectory& trajectory,
                                                    std::vector<Eigen::Vector3d> palette = {},
                                                    ExecutionCallbacks next = {});

}  // namespace easel::sim
