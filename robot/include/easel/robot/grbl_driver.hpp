#pragma once
// GRBL 1.1 driver: a pen plotter or a 3-axis gantry with a brush on Z, over a serial device or a
// TCP bridge. It paints the same ExecutionPlan as the UR driver and the simulated studio (G-code
// from grbl_gcode.hpp), streams it with character counting against the controller's 128-byte RX
// buffer, acknowledges a stroke when the dwell that ends its segment is answered (GRBL answers a
// G4 only once every motion before it has finished), and confirms every pause and stop with a
// status report. docs/robot.md ("GRBL") has the protocol, the settings and the fault behaviour.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "easel/robot/arm_driver.hpp"
#include "easel/robot/execution_plan.hpp"
#include "easel/robot/grbl_gcode.hpp"
#include "easel/robot/grbl_protocol.hpp"
#include "easel/robot/studio.hpp"

namespace easel::robot {
namespace detail {
class GrblLink;
}

/// Where the machine's soft limits put its space (GRBL setting $130–$132 are the sizes).
enum class GrblTravel {
  negative,   ///< [−$13x, 0] per axis: GRBL's default build, homing sets 0 at the switches
  positive,   ///< [0, $13x]: a build with HOMING_FORCE_SET_ORIGIN
  unchecked,  ///< no homing switches: the plan is not checked against $130–$132
};

/// Every option has its default here; GrblDriver's constructor validates them (validate()).
struct GrblDriverOptions {
  /// TCP (a serial-to-network bridge, a controller with a network port) when `host` is set,
  /// else the serial `device`.
  std::string host;
  std::uint16_t port = 0;
  std::string device;
  int baud = 115200;  ///< GRBL 1.1's rate
  StudioLayout studio;
  /// Deadline of every write, and the longest wait for an answer to `?` during a job before the
  /// link counts as lost.
  std::chrono::milliseconds io_timeout{1000};
  /// From opening the link to the first status report (an Arduino resets when its serial port
  /// opens and is silent for about 2 s).
  std::chrono::milliseconds connect_timeout{4000};
  /// `?` while a job runs (interface.md: at most 5–10 Hz), and while a hold or a stop is being
  /// confirmed (a short burst, so that pause and stop are confirmed quickly).
  std::chrono::milliseconds status_interval{100};
  std::chrono::milliseconds confirm_interval{20};
  /// From a stop (or a job's end on an error) to a status report at rest (Idle, Hold:0, Alarm)
  /// after feed hold and soft reset; beyond it the driver says it could not confirm.
  std::chrono::milliseconds stop_confirm_timeout{3000};
  /// `$H` may take this long.
  std::chrono::milliseconds homing_timeout{90000};
  /// The controller's serial RX buffer (GRBL 1.1: 128); character counting never exceeds it.
  std::size_t rx_buffer_bytes = grbl::kRxBufferBytes;
  /// Home (`$H`) on connect; needs homing enabled ($22=1).
  bool home = false;
  /// Clear an alarm with `$X` on connect. Never done unless asked: an alarm means the position
  /// may be lost.
  bool unlock = false;
  GrblTravel travel = GrblTravel::negative;
  /// A machine whose step ($100–$102) is coarser than this is refused.
  double max_step_mm = 0.1;
  /// After a lost link: attempts to reconnect (to put the machine in feed hold), first wait.
  int reconnect_attempts = 3;
  std::chrono::milliseconds reconnect_backoff{100};
  ExecutionPlanOptions plan;
  grbl::GcodeOptions gcode;
  /// Three axes; reach and tool speed are replaced from the settings on connect (the travel's
  /// diagonal and the slowest axis's $11x).
  Capabilities capabilities{3, 1000.0, false, 250.0, 0.0};
};

/// Throws std::invalid_argument naming the option that is out of range.
void validate(const GrblDriverOptions& options);

class GrblDriver final : public ArmDriver {
 public:
  explicit GrblDriver(GrblDriverOptions options);
  ~GrblDriver() override;

  /// Opens the link, waits for a status report, refuses an alarm unless `unlock` or `home` is
  /// set, resets a machine left in feed hold (flushing what a lost job left queued), reads `$$`
  /// and checks it (mm reports, steps, travel against the studio), homes when asked.
  Status connect() override;
  void disconnect() override;
  [[nodiscard]] Capabilities capabilities() const override;
  ExecutionResult execute(const planning::Trajectory& trajectory,
                          const ExecuteCallbacks& callbacks) override;
  /// Feed hold (`!`), sent at once; the job reports `paused` when GRBL says Hold:0.
  Status pause() override;
  /// Cycle start (`~`).
  Status resume() override;
  /// Feed hold, then soft reset once held; execute() returns `preempted` when a status report
  /// confirms the machine at rest, or says plainly that it could not.
  Status stop() override;
  [[nodiscard]] ArmState state() const override;
  /// A fresh `?` between jobs.
  Status refresh_state() override;

  /// The `$$` settings read by connect().
  [[nodiscard]] grbl::Settings settings() const;
  /// The last status report.
  [[nodiscard]] std::optional<grbl::Status> last_status() const;

 private:
  struct Job;

  void open_link();
  /// Lines from the controller within `timeout` (possibly none); throws detail::LinkError.
  std::vector<std::string> read_lines(std::chrono::milliseconds timeout);
  void write(std::string_view bytes);
  /// Sends `?` until a report arrives; ALARM:N lines met on the way are kept in `alarm`.
  grbl::Status wait_status(std::chrono::milliseconds timeout, int* alarm = nullptr);
  /// Send-response: one line, its push messages collected until `ok`; error:N is thrown as a
  /// detail::LinkError(controller_error) naming the command.
  std::vector<std::string> command(const std::string& line, std::chrono::milliseconds timeout);
  Status prepare_machine();
  Status read_and_check_settings();
  void record_status(const grbl::Status& report, int stroke, int segments_done);
  void set_driver_state(DriverState s);

  ExecutionResult run_job(Job& job);
  /// Handles one line during a job; false ends the loop with job's result set.
  bool handle_job_line(Job& job, const std::string& line);
  void acknowledge_line(Job& job);
  void stream_lines(Job& job);
  void poll_status(Job& job);
  /// Feed hold, wait for rest, soft reset, wait for Idle: the controller's word that nothing moves
  /// and nothing is queued; or the reason it could not be had.
  Status hold_and_reset(bool reset);
  ExecutionResult end_job(Job& job, const Status& status);
  /// Opens (a job's loop runs) or closes (it is ending: confirming a stop, the last report, a
  /// lost link) the job to pause(), resume() and stop() from other threads. Once it returns with
  /// `on` false, no `!` or `~` of theirs reaches the machine in this job.
  void accept_requests(bool on);
  /// Every line answered: the last report, and a hold that raced the job's end released.
  ExecutionResult finish_job(Job& job);
  ExecutionResult after_link_loss(Job& job, const std::string& why);

  GrblDriverOptions options_;
  /// Thread-safe for writes and close (pause/resume/stop write from other threads).
  std::unique_ptr<detail::GrblLink> link_;
  std::unique_ptr<grbl::LineReader> reader_;
  grbl::PositionTracker positions_;
  grbl::Settings settings_;
  Capabilities capabilities_;
  mutable std::mutex state_mutex_;
  ArmState state_;
  std::optional<grbl::Status> last_status_;
  bool connected_ = false;
  std::atomic<bool> executing_{false};
  std::atomic<bool> pause_requested_{false};
  std::atomic<bool> stop_requested_{false};
  /// Serializes pause(), resume() and stop() (checks and writes) against the job opening and
  /// closing to them: a `!` written after the job's last report would leave the machine in Hold.
  std::mutex control_mutex_;
  bool accepting_ = false;  ///< guarded by control_mutex_
};

}  // namespace easel::robot
