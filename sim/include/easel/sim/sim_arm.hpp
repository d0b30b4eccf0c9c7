#pragma once
// The simulated studio behind robot::ArmDriver: what the pipeline paints with when no real arm is
// attached, and what a session recorder watches.
//
// A planned paint motion asks for a footprint radius (Motion::radius_mm); a brush realises it by
// pressing: the bristle footprint grows with compression (BrushOptions), so SimArm presses each
// paint motion just deep enough for its radius, within what the brush can do.

#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <string>

#include "easel/robot/arm_driver.hpp"
#include "easel/sim/canvas_camera.hpp"
#include "easel/sim/studio.hpp"

namespace easel::sim {

/// Where sense_canvas() gets its image.
enum class CanvasSensing {
  camera_when_available,  ///< the canvas camera; the simulator's canvas (logged) without GL
  camera,                 ///< the canvas camera; throws RendererUnavailable without GL
  truth,                  ///< the simulator's canvas texture (no rendering)
};

struct SimArmOptions {
  StudioOptions studio;
  CanvasSensing canvas_sensing = CanvasSensing::camera_when_available;
  /// The camera over the canvas (the photo is taken with the arm parked out of its view).
  CanvasCameraOptions canvas_camera;
  /// The shallowest press of a paint motion: enough for the contact force to clear
  /// BrushOptions::contact_threshold_n with margin. Sets the smallest footprint the arm paints.
  double min_press_mm = 0.25;
};

/// For a recorder: everything the studio reports, in its own terms (joints in chain order, world
/// frame), in addition to the ArmDriver callbacks.
struct StudioObservers {
  std::function<void(const StudioState&)> on_state;
  std::function<void(int motion, const MotionTrace&)> on_motion_done;
};

class SimArm final : public robot::ArmDriver {
 public:
  /// Throws std::invalid_argument for a bad arm or options (see Studio, load_arm).
  explicit SimArm(Scene scene, SimArmOptions options = {});
  [[nodiscard]] static std::unique_ptr<SimArm> from_scene_file(
      const std::filesystem::path& scene_file, SimArmOptions options = {});

  robot::Status connect() override;
  void disconnect() override;
  /// Reach from the chain's link lengths, force sensing, the brush's footprint range.
  [[nodiscard]] robot::Capabilities capabilities() const override;

  /// Presses every paint motion for its radius (pressed_for_footprints), then runs the studio.
  /// invalid_goal names the unreachable strokes (the studio's reachability check) or what else is
  /// wrong with the trajectory; preempted after stop().
  robot::ExecutionResult execute(const planning::Trajectory& trajectory,
                                 const robot::ExecuteCallbacks& callbacks) override;
  robot::Status pause() override;
  robot::Status resume() override;
  robot::Status stop() override;
  [[nodiscard]] robot::ArmState state() const override;

  /// The painted canvas as the camera sees it (8-bit BGR, row 0 at the canvas's top edge,
  /// `canvas_px_per_mm()` pixels per mm): rendered by the canvas camera, located by the ArUco
  /// markers at its corners and rectified (SimArmOptions::canvas_sensing). Throws
  /// perception::CanvasNotFound when the photo shows no markers.
  [[nodiscard]] cv::Mat sense_canvas() const;
  /// The simulator's canvas texture (ground truth for sense_canvas()).
  [[nodiscard]] cv::Mat canvas_truth() const;
  /// What sense_canvas() uses, and why (e.g. the renderer's reason when there is no GL).
  [[nodiscard]] std::string canvas_sensing_source() const;
  [[nodiscard]] double canvas_px_per_mm() const;
  /// A fresh canvas, for the next job.
  void clear_canvas();
  /// Paint colours (linear rgb 0..1) by palette index, instead of the pots' own.
  void set_palette(std::vector<Eigen::Vector3d> rgb);

  /// Replaces the recorder's callbacks; they run on the thread inside execute().
  void set_observers(StudioObservers observers);
  /// The studio's report of the last execute(): per-motion traces, sim and wall time.
  [[nodiscard]] ExecutionReport last_report() const;

  /// The trajectory as the studio runs it: paint motions (and the touch-down point of their
  /// approach) at least as deep as the footprint they ask for needs.
  [[nodiscard]] planning::Trajectory pressed_for_footprints(
      const planning::Trajectory& trajectory) const;
  /// The press depth (mm, >= min_press_mm) whose footprint is `radius_mm`, clamped to the brush.
  [[nodiscard]] double press_for_radius(double radius_mm) const;

  [[nodiscard]] const Studio& studio() const { return studio_; }

 private:
  Studio studio_;
  SimArmOptions options_;
  std::atomic<bool> connected_{false};
  std::atomic<bool> executing_{false};
  std::atomic<bool> paused_{false};
  std::atomic<bool> stop_requested_{false};
  std::atomic<int> completed_segments_{0};
  mutable std::mutex mutex_;  // guards observers_ and report_
  StudioObservers observers_;
  ExecutionReport report_;
  mutable std::mutex camera_mutex_;  // guards the lazily made canvas camera
  mutable bool camera_tried_ = false;
  mutable std::unique_ptr<CanvasCamera> camera_;
  mutable std::string camera_unavailable_;
};

}  // namespace easel::sim
