#pragma once
// The boundary between Easel and an arm: a driver takes a planned tool path (canvas frame, mm),
// maps it to the robot with the studio layout it was made with, paints it, and reports progress
// stroke by stroke.
//
// Every driver (the Universal Robots driver here, the simulated studio elsewhere) implements this
// one interface, so the pipeline never knows which arm it is painting with.

#include <Eigen/Core>
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "easel/planning/trajectory.hpp"

namespace easel::robot {

/// Result codes. 0 … −5 are control_msgs/FollowJointTrajectory's `error_code` values with the same
/// meaning; the others are the failures a real arm adds (links, safety system, the user).
enum class ErrorCode : int {
  successful = 0,
  invalid_goal = -1,  ///< the trajectory cannot be painted (out of reach, unknown pot, too long)
  invalid_joints = -2,
  old_header_timestamp = -3,
  path_tolerance_violated = -4,
  goal_tolerance_violated = -5,
  preempted = -10,          ///< stop() was called
  not_connected = -11,      ///< connect() has not succeeded (or disconnect() was called)
  connection_failed = -12,  ///< a link could not be (re)established within the reconnect budget
  timeout = -13,            ///< the peer did not answer within the configured timeout
  protocol_error = -14,     ///< the peer answered with something that is not the protocol
  protective_stop = -15,    ///< the arm's safety system stopped the motion (collision, limits)
  emergency_stop = -16,     ///< an emergency stop was pressed
  controller_error =
      -17,            ///< the controller stopped the program on its own (script error, pendant)
  unavailable = -18,  ///< the requested driver does not exist in this build
};

[[nodiscard]] std::string to_string(ErrorCode code);

/// Outcome of a command: `code == successful` or a message that says what went wrong.
struct Status {
  ErrorCode code = ErrorCode::successful;
  std::string message;

  [[nodiscard]] bool ok() const { return code == ErrorCode::successful; }
  static Status success() { return {}; }
};

enum class DriverState {
  disconnected,
  idle,  ///< connected, nothing running
  executing,
  paused,
  reconnecting,  ///< a link was lost during a job; the driver is trying to get it back
  faulted,       ///< stopped by an error; connect() again to recover
};

[[nodiscard]] std::string to_string(DriverState state);

/// What the arm can do, for planning and for refusing trajectories up front.
struct Capabilities {
  int degrees_of_freedom = 6;
  double reach_mm = 850.0;  ///< the workspace: a sphere of this radius about the robot base
  bool force_sensing = false;
  double max_tool_speed_mm_s = 250.0;
  double max_joint_speed_rad_s = 1.0;
  /// The brush's footprint radii the arm can paint (0 = not known). Feedback strokes finer than the
  /// smallest footprint cannot be painted, so planners cap their brushes to this range.
  double min_footprint_radius_mm = 0.0;
  double max_footprint_radius_mm = 0.0;
};

/// The program on the controller that moves the arm, as the driver last saw it.
struct ControlProgram {
  /// "stopped", "playing", "pausing", "paused", "resuming", "stopping"; "unknown" before the
  /// first sample.
  std::string state = "unknown";
  /// It stops the arm by itself when the driver's keep-alive stops (UR: rtde_set_watchdog).
  bool watchdog_armed = false;
  /// Seconds since this driver last fed the watchdog; −1 when it is not feeding one.
  double keepalive_age_s = -1.0;
};

/// A snapshot of the arm, published on every state sample.
struct ArmState {
  DriverState driver_state = DriverState::disconnected;
  std::vector<double> joints_rad;                              ///< empty when unknown
  Eigen::Vector3d tool_position_mm = Eigen::Vector3d::Zero();  ///< tool tip in the robot base frame
  Eigen::Vector3d tool_rotation_vector = Eigen::Vector3d::Zero();  ///< axis·angle, base frame
  std::array<double, 6> wrench{};  ///< force (N) and torque (N·m) at the tool
  int stroke = -1;  ///< stroke of the segment in progress (−1 during dips, washes, after the last)
  int completed_segments = 0;  ///< program segments the controller has acknowledged
  double controller_time_s = 0.0;
  /// The arm's safety system: "normal", "reduced", "protective_stop", "recovery",
  /// "safeguard_stop", "system_emergency_stop", "robot_emergency_stop", "violation", "fault" (and
  /// the e-Series' other modes, robot/src/ur_safety.cpp); empty when the driver does not know.
  std::string safety_status;
  ControlProgram control_program;
};

struct StrokeProgress {
  int stroke = -1;       ///< the planned stroke's index
  int strokes_done = 0;  ///< how many strokes are finished, this one included
  int strokes_total = 0;
};

struct ExecuteCallbacks {
  std::function<void(const StrokeProgress&)> on_stroke_done;  ///< once per stroke, in order
  std::function<void(const ArmState&)> on_state;              ///< every state sample
  /// Once, before the first motion, with the plan's duration on the arm's own clock
  /// (ArmState::controller_time_s) as estimated from its motion profiles; drivers that cannot
  /// tell do not call it.
  std::function<void(double planned_duration_s)> on_planned;
};

struct ExecutionResult {
  Status status;
  std::vector<int> strokes_done;  ///< stroke indices acknowledged by the arm, in order
  int reconnects = 0;             ///< links re-established during the job
  /// The execution plan's duration as estimated before it ran (robot/motion_profile.hpp); 0 when
  /// the driver cannot tell.
  double planned_duration_s = 0.0;
  /// The job ended (stop, cancel, give-up, error) without the controller confirming that the arm
  /// is at rest: it may still be moving. status.message says so first.
  bool motion_unconfirmed = false;
};

/// Thread use: execute() blocks its caller; pause(), resume(), stop() and state() may be called
/// from any other thread while it runs.
class ArmDriver {
 public:
  virtual ~ArmDriver() = default;

  virtual Status connect() = 0;
  virtual void disconnect() = 0;
  [[nodiscard]] virtual Capabilities capabilities() const = 0;

  /// Paints the trajectory (canvas frame, mm). Returns when every stroke is done or on the first
  /// error; after an error `strokes_done` tells which strokes are on the canvas.
  virtual ExecutionResult execute(const planning::Trajectory& trajectory,
                                  const ExecuteCallbacks& callbacks) = 0;

  /// Holds the arm in place mid-motion; resume() continues from there.
  virtual Status pause() = 0;
  virtual Status resume() = 0;
  /// Ends the running job; execute() returns ErrorCode::preempted.
  virtual Status stop() = 0;

  [[nodiscard]] virtual ArmState state() const = 0;

  /// Reads a fresh sample from the arm into state() while no job runs (a job keeps state() live
  /// itself), e.g. the tool pose after the user jogged the arm. Drivers whose state is always live
  /// need not override it.
  virtual Status refresh_state() { return Status::success(); }
};

}  // namespace easel::robot
