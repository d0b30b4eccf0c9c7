#pragma once
// The simulated studio: the scene's arm as a Bullet multibody (btMultiBodyDynamicsWorld at a fixed
// step), joint motors tracking the IK solution along a planned trajectory, a spring-loaded bristle
// tip whose contact with the canvas is the force sensor, and paint deposited where the brush
// touches.
//
// This is the simulator's own API; a robot::ArmDriver adapter (SimArm) wraps it.

#include <Eigen/Geometry>
#include <filesystem>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "easel/planning/trajectory.hpp"
#include "easel/robot/execution_plan.hpp"
#include "easel/robot/studio.hpp"
#include "easel/sim/arm.hpp"
#include "easel/sim/model_paint_surface.hpp"
#include "easel/sim/paint_surface.hpp"
#include "easel/sim/reachability.hpp"
#include "easel/sim/scene.hpp"

namespace easel::sim {

struct PhysicsOptions {
  double step_hz = 240.0;
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
  /// btMultiBodyJointMotor gains: the share of the position error corrected per step, and of the
  /// velocity error.
  double motor_position_gain = 0.5;
  double motor_velocity_gain = 1.0;
  /// Motor impulse cap per step is effort × dt × this (URDF effort 0 means 1000 N·m).
  double motor_effort_scale = 1.0;
  int solver_iterations = 20;
  /// Arm links collide with the canvas and table too (off: only the bristle tip touches anything).
  bool arm_collides = false;
};

struct BrushOptions {
  double stiffness_n_per_mm = 0.3;  ///< bristle spring along the brush axis
  double damping_ratio = 0.7;
  /// The tip body's mass; a numerical device (its weight is compensated), small but stable at the
  /// step rate.
  double tip_mass_kg = 0.01;
  double max_compression_mm = 8.0;
  double tip_radius_mm =
      1.0;  ///< collision sphere at the tip; also the footprint radius when just touching
  double footprint_growth = 1.2;  ///< footprint radius gained per mm of compression
  double max_footprint_radius_mm = 8.0;
  /// Below this normal force the brush counts as off the canvas (no paint, stroke not touching).
  double contact_threshold_n = 0.01;
};

struct PaintOptions {
  /// Stroke length a full load paints before it runs dry (load falls linearly); the 2D paint
  /// model's default, so both run dry alike.
  double capacity_mm = planning::PaintModelOptions{}.capacity_mm;
  double dab_opacity = 0.35;    ///< per step, scaled by the load
  ModelSurfaceOptions surface;  ///< the default surface: planning's 2D paint model
};

struct StudioOptions {
  PhysicsOptions physics;
  BrushOptions brush;
  PaintOptions paint;
  /// Dip depth, clearances, dwells, accelerations: the numbers a real studio's file gives its UR
  /// (robot::StudioLayout), so the simulated arm runs the plan the real one would.
  robot::StudioMoves moves;
  ReachabilityOptions reachability;
  /// IK while tracking: warm-started every step, so no restarts are needed.
  IkOptions tracking_ik = [] {
    IkOptions o;
    o.restarts = 0;
    o.max_iterations = 20;
    return o;
  }();
  /// Pacing: 0 runs as fast as the machine allows (faster than real time); r > 0 holds simulated
  /// time to r times wall-clock time (1 = real time, for watching).
  double playback_rate = 0.0;
  int state_every_n_steps = 24;  ///< how often on_state fires (24 steps = 10 Hz at 240 Hz)
  /// Makes the canvas's paint model; the default is ModelPaintSurface with `paint.surface`.
  std::function<std::unique_ptr<PaintSurface>(double width_mm, double height_mm)> surface_factory;
};

struct StudioState {
  double time_s = 0.0;
  Eigen::VectorXd joints;  ///< measured, chain order
  Eigen::Isometry3d tool_pose =
      Eigen::Isometry3d::Identity();    ///< brush tip (uncompressed) in the world
  double contact_force_n = 0.0;         ///< normal force of the canvas on the bristles
  double bristle_compression_mm = 0.0;  ///< >= 0
  double footprint_radius_mm = 0.0;     ///< 0 off the canvas
  int motion = -1;                      ///< index into the trajectory's motions
  int stroke = -1;
  double paint_load = 0.0;  ///< 0..1
  int colour = -1;          ///< the paint on the brush, -1 for clean
};

/// What happened during one motion of the trajectory.
struct MotionTrace {
  planning::MotionKind kind = planning::MotionKind::travel;
  int stroke = -1;
  bool completed = false;
  double contact_fraction = 0.0;  ///< share of the motion's steps with the brush on the canvas
  double mean_force_n = 0.0;      ///< over the steps in contact
  double max_force_n = 0.0;
  std::vector<planning::ToolPoint>
      contact_path;                       ///< footprint centres in the canvas frame (z = 0), mm
  std::vector<double> contact_radius_mm;  ///< the footprint's radius at each contact_path point
};

struct ExecutionReport {
  int strokes_planned = 0;
  int strokes_executed =
      0;  ///< paint motions completed with the brush on the canvas for most of their length
  bool stopped = false;
  double sim_time_s = 0.0;
  /// The plan's duration as a UR controller would run it (robot/motion_profile.hpp), computed
  /// before it ran: what sim_time_s is compared against.
  double planned_duration_s = 0.0;
  int plan_segments = 0;
  double wall_time_s = 0.0;
  long steps = 0;
  std::vector<MotionTrace> motions;  ///< one per trajectory motion, in order

  [[nodiscard]] double real_time_factor() const {
    return wall_time_s > 0.0 ? sim_time_s / wall_time_s : 0.0;
  }
};

struct ExecutionCallbacks {
  std::function<void(const StudioState&)> on_state;
  std::function<void(int motion, const MotionTrace&)> on_motion_done;
  /// Before the first step: the plan's duration in simulated seconds (ExecutionReport's
  /// planned_duration_s).
  std::function<void(double planned_duration_s)> on_planned;
};

/// Mean distance (mm) from the painted footprint centres to the planned paint polylines of their
/// strokes.
[[nodiscard]] double mean_centreline_error_mm(const planning::Trajectory& trajectory,
                                              const ExecutionReport& report);

class Studio {
 public:
  /// Builds the physics world from the scene. Throws std::invalid_argument for a bad arm (see
  /// load_arm).
  explicit Studio(Scene scene, StudioOptions options = {});
  [[nodiscard]] static Studio from_scene_file(const std::filesystem::path& scene_file,
                                              StudioOptions options = {});
  ~Studio();
  Studio(Studio&&) noexcept;
  Studio& operator=(Studio&&) noexcept;

  [[nodiscard]] ReachabilityReport check(const planning::Trajectory& trajectory) const;
  /// check_workspace with this studio's options: the canvas corners, pots and water cup.
  [[nodiscard]] ReachabilityReport check_workspace() const;
  /// The execution plan execute() runs: the robot module's, built for this scene's layout
  /// (studio_layout.hpp). Throws std::invalid_argument like robot::build_execution_plan.
  [[nodiscard]] robot::ExecutionPlan plan(const planning::Trajectory& trajectory) const;
  /// The plan's duration on a controller that follows robot/motion_profile.hpp's profiles, joint
  /// moves timed with this arm's inverse kinematics from its present configuration.
  [[nodiscard]] double estimate_duration_s(const robot::ExecutionPlan& plan) const;
  /// Runs the trajectory to the end (or until stop()). Refuses (std::invalid_argument naming the
  /// unreachable strokes) when the reachability check fails, and when the trajectory's canvas is
  /// larger than the scene's.
  ExecutionReport execute(const planning::Trajectory& trajectory,
                          const ExecutionCallbacks& callbacks = {});

  /// Thread-safe; take effect at the next physics step.
  void pause();
  void resume();
  void stop();

  [[nodiscard]] StudioState state() const;
  [[nodiscard]] cv::Mat canvas_image() const;
  /// A fresh canvas (a new surface from the factory). Call between executions.
  void clear_canvas();
  /// Replaces the paint colours (index = palette colour) used instead of the pots' rgb. Call
  /// between executions.
  void set_palette(std::vector<Eigen::Vector3d> rgb);
  [[nodiscard]] const Scene& scene() const;
  [[nodiscard]] const Arm& arm() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace easel::sim
