#pragma once
// URScript programs for the UR secondary interface (port 30002): one `def … end` program per job
// (or per resumption), moves with blend radii, and a progress counter in an RTDE output integer
// register.
//
// Progress is written after each segment with write_output_integer_register. The value carries a
// program tag in its upper 16 bits and the number of finished segments in the lower 16, so a stale
// register left by an earlier program can never be read as progress of this one.

#include <Eigen/Core>
#include <array>
#include <string>

#include "easel/robot/calibration.hpp"
#include "easel/robot/execution_plan.hpp"

namespace easel::robot {

// Speeds, accelerations, blends and dwells come from the plan (StudioMoves), the same numbers the
// simulated studio executes.
struct UrScriptOptions {
  /// On resumption the brush first backs off along its own axis by this much before travelling, so
  /// it never drags across the canvas from wherever the link loss left it.
  double resume_lift_mm = 15.0;
  /// output_int_register_<n>: 24–47 are the RTDE clients' (0–23 belong to fieldbus and PLC).
  int progress_register = 24;
  /// input_int_register_<n> the driver writes as a keep-alive while a job runs.
  int keepalive_register = 24;
  /// The program's watchdog: rtde_set_watchdog(keep-alive, this many Hz, "stop"): the controller
  /// stops the program, and the arm, when the keep-alive has not changed for 1/f s (PC gone,
  /// link lost, driver killed). 0 leaves the watchdog out.
  double watchdog_hz = 4.0;
  std::string program_name = "easel_job";
};

struct UrProgram {
  int first_segment = 0;  ///< resume point; segments before it are already painted
  int tag = 1;            ///< 1 … 32767, different for every program sent
  bool resume = false;    ///< prefix the lift-off move
  BrushTip tip;
};

inline constexpr int kMaxProgramTag = 32767;

[[nodiscard]] std::int32_t encode_progress(int tag, int segments_done);
struct Progress {
  int tag = 0;
  int segments_done = 0;
};
[[nodiscard]] Progress decode_progress(std::int32_t value);

/// UR pose: metres and axis·angle rotation vector.
[[nodiscard]] std::array<double, 6> to_ur_pose(const Eigen::Vector3d& position_mm,
                                               const Eigen::Matrix3d& axes);

/// Throws std::invalid_argument when first_segment or tag is out of range.
[[nodiscard]] std::string generate_urscript(const ExecutionPlan& plan, const UrProgram& program,
                                            const UrScriptOptions& options = {});

}  // namespace easel::robot
