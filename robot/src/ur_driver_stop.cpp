// How a UR job's end is made safe: every path that ends a job other than by finishing it asks the
// controller to stop and reads back, from RTDE, that no program runs; or it says plainly that it
// could not (docs/robot.md, "Faults").
#include <chrono>
#include <thread>

#include "easel/robot/ur_driver.hpp"
#include "ur_driver_links.hpp"

namespace easel::robot {
namespace {

using Clock = std::chrono::steady_clock;

// Replaces whatever program runs (the secondary interface runs the newest program it receives)
// and brings the arm to rest: the way to stop a program when the Dashboard server refuses to.
constexpr const char* kHaltProgram = "def easel_halt():\n  stopj(2.0)\nend\n";

}  // namespace

// The controller's runtime state, reopening the RTDE stream when it is down; −1 when unreadable.
int UrDriver::fresh_runtime_state(std::string& problem) {
  try {
    const detail::RtdeSample s = links_->rtde.read_sample(options_.io_timeout);
    last_runtime_state_ = s.runtime_state;
    last_register_ = s.progress_register;
    return s.runtime_state;
  } catch (const detail::LinkError& e) {
    problem = std::string("RTDE: ") + e.what();
  }
  if (Status fresh = resubscribe_rtde(); !fresh.ok()) {
    problem = "RTDE: " + fresh.message;
    return -1;
  }
  return last_runtime_state_;
}

// One Dashboard `stop`, on a fresh session when asked (a session opened in local mode keeps
// refusing after the switch to remote). The reply is returned, not trusted: RTDE decides.
std::string UrDriver::dashboard_stop(bool fresh_session, std::string& problem) {
  std::lock_guard lock(dashboard_mutex_);
  try {
    if (fresh_session || !links_->dashboard.is_open()) {
      links_->dashboard.close();
      links_->dashboard.connect(options_.host, options_.ports.dashboard, options_.io_timeout);
    }
    const std::string reply = links_->dashboard.command("stop", options_.io_timeout);
    if (reply.rfind("Stopped", 0) != 0) {
      std::string remote;
      try {
        remote = links_->dashboard.command("is in remote control", options_.io_timeout);
      } catch (const detail::LinkError&) {
        remote = "unknown";
      }
      problem = "the Dashboard server answered 'stop' with '" + reply +
                "' (is in remote control: " + remote + ")";
    }
    return reply;
  } catch (const detail::LinkError& e) {
    problem = std::string("Dashboard: ") + e.what();
    return {};
  }
}

Status UrDriver::ensure_arm_stopped(std::chrono::milliseconds watch) {
  Status stopped = stop_and_confirm();
  // A program still compiling reads as stopped: watch for a late start, and stop it too.
  const auto until = Clock::now() + watch;
  std::string problem;
  while (stopped.ok() && Clock::now() < until) {
    const int rs = fresh_runtime_state(problem);
    if (rs == detail::kPlaying || rs == detail::kPausing || rs == detail::kPaused ||
        rs == detail::kResuming) {
      stopped = stop_and_confirm();
    } else if (rs < 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  return stopped;
}

Status UrDriver::stop_and_confirm() {
  const auto deadline = Clock::now() + options_.stop_confirm_timeout;
  std::string problem = "no answer yet";
  for (int round = 0; Clock::now() < deadline; ++round) {
    // Escalate: the Dashboard stop, the same on a fresh session, then a program that halts.
    if (round == 2) {
      try {
        detail::send_program(options_.host, options_.ports.secondary, kHaltProgram,
                             options_.io_timeout);
      } catch (const detail::LinkError& e) {
        problem += "; secondary interface: " + std::string(e.what());
      }
    } else if (round < 2) {
      (void)dashboard_stop(round == 1, problem);
    } else {
      (void)dashboard_stop(true, problem);
    }
    // A stop takes the controller a few samples (a program mid-move decelerates first).
    const auto settle = std::min(deadline, Clock::now() + std::chrono::milliseconds(500));
    while (Clock::now() < settle) {
      const int rs = fresh_runtime_state(problem);
      if (rs == detail::kStopped) return Status::success();
      if (rs < 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  return Status{ErrorCode::controller_error,
                "the arm may still be moving: check the pendant (the controller did not confirm "
                "within " +
                    std::to_string(options_.stop_confirm_timeout.count()) +
                    " ms that the program stopped; last: " + problem + ")"};
}

}  // namespace easel::robot
