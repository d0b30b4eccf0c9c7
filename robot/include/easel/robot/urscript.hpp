#pragma once
// The UR side of the execution plan: the resident control program (robot/resources/
// easel_control.script, sent once per job or resumption) and the motion messages it reads from the
// driver. The program is the same few dozen lines for every job; the plan reaches it as a stream
// of fixed-size messages, so nothing the controller compiles grows with the painting.
//
// Progress is written to an RTDE output integer register after each segment. The value carries a
// program tag in its upper 16 bits and the number of finished segments in the lower 16, so a stale
// register left by an earlier program can never be read as progress of this one. A second register
// counts the messages the program has read, which is the driver's flow control.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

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
  /// output_int_register_<n> the program counts the messages it has read in.
  int consumed_register = 25;
  /// input_int_register_<n> the driver writes as a keep-alive while a job runs.
  int keepalive_register = 24;
  /// The program's watchdog: rtde_set_watchdog(keep-alive, this many Hz, "stop"): the controller
  /// stops the program, and the arm, when the keep-alive has not changed for 1/f s (PC gone,
  /// link lost, driver killed). Must be > 0: the driver never runs a program without it.
  double watchdog_hz = 4.0;
  /// The program stops the arm (stopj) when the motion link stays silent this long while it waits
  /// for the next message, or closes. The driver refills the window every RTDE sample, so a wait
  /// this long means the driver is gone even if the keep-alive somehow still changes.
  double motion_read_timeout_s = 1.0;
  /// Messages the driver sends ahead of the program: the most the controller ever holds of a job
  /// (64 × 48 bytes), and enough moves queued that blends never wait for the network.
  int window_messages = 64;
};

/// The longest script the driver sends to the controller, in lines. The resident program is ~55;
/// controllers compile a script before running it and socket programs of thousands of lines are
/// reported to fail, so anything near this bound is a bug.
inline constexpr int kMaxScriptLines = 200;

struct UrProgram {
  int first_segment = 0;  ///< resume point; segments before it are already painted
  int tag = 1;            ///< 1 … 32767, different for every program sent
  bool resume = false;    ///< start with the lift-off move
  BrushTip tip;
  std::string
      host;  ///< where the program connects back to: the driver's address as the arm sees it
  std::uint16_t port = 0;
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

/// One message of the motion stream: [kind, x, y, z, rx, ry, rz, speed, acceleration, blend, dwell,
/// progress], every quantity × 1e6 (see easel_control.script).
enum class MotionCommand : std::int32_t { end = 0, linear = 1, joint = 2, tool_lift = 3 };
using MotionMessage = std::array<std::int32_t, 12>;
inline constexpr std::size_t kMotionMessageBytes = std::tuple_size_v<MotionMessage> * 4;

/// The resident control program with this job's values in place. Throws std::invalid_argument for
/// a tag, register, frequency or host that the controller would not take.
[[nodiscard]] std::string control_program(const UrProgram& program,
                                          const UrScriptOptions& options = {});

/// The messages that paint `plan` from `program.first_segment` on (the lift first when resuming;
/// the first move a joint move, as the arm may be anywhere), ending with MotionCommand::end. Throws
/// std::invalid_argument when first_segment is out of range or a value does not fit the wire.
[[nodiscard]] std::vector<MotionMessage> motion_messages(const ExecutionPlan& plan,
                                                         const UrProgram& program,
                                                         const UrScriptOptions& options = {});

/// Big-endian, as socket_read_binary_integer reads it.
[[nodiscard]] std::array<std::uint8_t, kMotionMessageBytes> to_wire(const MotionMessage& m);

}  // namespace easel::robot
