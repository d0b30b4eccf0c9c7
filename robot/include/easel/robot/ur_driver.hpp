#pragma once
// Universal Robots driver: URScript to the secondary interface, RTDE for state and progress, the
// Dashboard server for play/pause/stop and the robot's mode. See docs/robot.md for the protocol
// details and the fault behaviour.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include "easel/robot/arm_driver.hpp"
#include "easel/robot/execution_plan.hpp"
#include "easel/robot/studio.hpp"
#include "easel/robot/urscript.hpp"

namespace easel::robot {
namespace detail {
struct RtdeSample;
struct RtdeRegisters;
}  // namespace detail

struct UrPorts {
  std::uint16_t dashboard = 29999;
  std::uint16_t secondary = 30002;
  std::uint16_t rtde = 30004;
};

struct UrDriverOptions {
  std::string host = "127.0.0.1";
  UrPorts ports;
  StudioLayout studio;
  /// Deadline of every single read and write, and the longest silence tolerated on the RTDE stream.
  std::chrono::milliseconds io_timeout{1000};
  /// Time from sending a program until the controller reports it running.
  std::chrono::milliseconds program_start_timeout{3000};
  /// How long a job's end may take to confirm, from RTDE, that the program stopped (Dashboard
  /// stop, again on a fresh session, then a halting program) before it says it could not.
  std::chrono::milliseconds stop_confirm_timeout{3000};
  double rtde_frequency_hz = 125.0;
  /// Reconnection after a lost link: attempts, first wait, doubling up to max_backoff.
  int reconnect_attempts = 6;
  std::chrono::milliseconds initial_backoff{50};
  std::chrono::milliseconds max_backoff{1000};
  /// The port the control program connects back to for its motion messages (on the driver's
  /// address facing the arm); 0 takes a free port. Set one when a firewall sits between them.
  std::uint16_t motion_port = 0;
  ExecutionPlanOptions plan;
  UrScriptOptions script;
  /// UR5e reach and joint speed; the tool speed is the painting cap, far below the arm's 1 m/s.
  /// No force sensing: the driver reads the wrench but does not use force_mode, so the brush's
  /// contact is the planned depth alone.
  Capabilities capabilities{6, 850.0, false, 250.0, 3.14};
};

class UrDriver final : public ArmDriver {
 public:
  explicit UrDriver(UrDriverOptions options);
  ~UrDriver() override;

  Status connect() override;
  void disconnect() override;
  [[nodiscard]] Capabilities capabilities() const override { return options_.capabilities; }
  ExecutionResult execute(const planning::Trajectory& trajectory,
                          const ExecuteCallbacks& callbacks) override;
  Status pause() override;
  Status resume() override;
  Status stop() override;
  [[nodiscard]] ArmState state() const override;
  /// The RTDE stream is read from connect() to disconnect() (between jobs by the driver's own
  /// reader), so state() is live; this reopens the stream only when that reader lost it.
  Status refresh_state() override;

 private:
  struct Links;
  struct Job;

  detail::RtdeSample open_links();
  Status resubscribe_rtde();
  [[nodiscard]] detail::RtdeRegisters rtde_registers() const;
  Status check_robot_ready(const detail::RtdeSample& first);
  ExecutionResult run_job(Job& job);
  /// Every end but the program's own completion: the arm confirmed at rest (watching `watch` for
  /// a program that starts late), or the result says it could not be (motion_unconfirmed).
  ExecutionResult end_job(Job& job, Status s,
                          std::chrono::milliseconds watch = std::chrono::milliseconds(0));
  struct LinkLoss;
  /// After a lost link: reconnected (nullopt), or why the job ends.
  std::optional<Status> recover_link(Job& job, LinkLoss& loss);
  /// The sample into state() and the job's callbacks.
  void publish_sample(Job& job, const detail::RtdeSample& s);
  /// What the sample says of the job's program: nullopt to go on; else why the job ends and how
  /// long to watch for a late start.
  std::optional<std::pair<Status, std::chrono::milliseconds>> program_verdict(
      Job& job, const detail::RtdeSample& s);
  /// Takes the progress register's word for the segments done (of this job's program only).
  void acknowledge(Job& job, std::int32_t progress_register);
  void keep_alive(Job& job);
  /// After the program stopped on its own: a safety mode that RTDE reports within 300 ms.
  std::optional<Status> safety_after_stop();
  void send_job_program(Job& job, bool resume);
  /// Sends the control program as many messages as the window allows past what it has read.
  void feed_motion(Job& job, const detail::RtdeSample& sample);
  /// The program painted everything: wait for it to end (it reads the end message and returns).
  ExecutionResult finish_completed(Job& job);
  [[nodiscard]] std::string motion_endpoint() const;
  void follow_requests(Job& job, int runtime_state);
  Status reconnect(Job& job);
  void set_driver_state(DriverState s);
  /// Between jobs: reads every RTDE sample into state() (a controller drops a client that stops
  /// reading), reopening the stream when it is lost. Stops while a job reads it.
  void idle_read_loop();
  void start_idle_reader();
  /// Takes a sample into state() and the last runtime state and register.
  void record_sample(const detail::RtdeSample& sample);
  void stop_idle_reader();
  /// After a stop, cancel, give-up or error: the controller's word that no program runs, or the
  /// reason it could not be had ("the arm may still be moving: check the pendant …").
  /// `watch`: how long to keep watching for a program that starts late (one still compiling reads
  /// as stopped) and stop that too.
  Status ensure_arm_stopped(std::chrono::milliseconds watch = std::chrono::milliseconds(0));
  Status stop_and_confirm();
  int fresh_runtime_state(std::string& problem);
  std::string dashboard_stop(bool fresh_session, std::string& problem);

  UrDriverOptions options_;
  std::unique_ptr<Links> links_;
  mutable std::mutex
      dashboard_mutex_;  ///< guards the dashboard link (pause/resume/stop come from other threads)
  mutable std::mutex state_mutex_;
  std::mutex rtde_mutex_;  ///< one reader of the RTDE stream at a time: the idle reader or a job
  std::thread idle_reader_;
  std::atomic<bool> idle_reader_stop_{false};
  /// The idle reader lost the stream and has not reopened it.
  std::atomic<bool> rtde_stale_{false};
  std::atomic<std::uint64_t> fresh_requested_{0};  ///< refresh_state() tickets
  std::atomic<std::uint64_t> fresh_served_{0};     ///< the idle reader's answers to them
  ArmState state_;
  std::atomic<bool> executing_{false};
  std::atomic<bool> pause_requested_{false};
  std::atomic<bool> stop_requested_{false};
  std::atomic<bool> pause_pending_{false};   ///< asked for, not yet seen PAUSED on the controller
  std::atomic<bool> resume_pending_{false};  ///< asked for, not yet seen PLAYING
  std::atomic<int> last_runtime_state_{-1};
  std::atomic<std::int32_t> last_register_{-1};
  int next_tag_ = 1;
};

}  // namespace easel::robot
