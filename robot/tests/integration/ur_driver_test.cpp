// The UR driver against the fake controller over real TCP on 127.0.0.1: happy path, pause/resume, a
// dropped link, safety stops and broken peers. Simulated time runs faster than real time
// (time_scale).

#include "easel/robot/ur_driver.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "../test_scenes.hpp"
#include "easel/robot/testing/fake_ur_controller.hpp"

namespace easel::robot {
namespace {

using namespace std::chrono_literals;
using testing::FakeUrController;
using testing::FakeUrOptions;
using testing::FaultKind;
using Clock = std::chrono::steady_clock;

constexpr double kTolerance_mm = 0.1;

UrDriverOptions options_for(const FakeUrController& fake) {
  UrDriverOptions o;
  o.host = "127.0.0.1";
  o.ports = fake.ports();
  o.studio = test::test_studio();
  o.io_timeout = 1000ms;  // generous: the machine running the tests may be busy
  o.program_start_timeout = 2000ms;
  o.reconnect_attempts = 5;
  o.initial_backoff = 20ms;
  o.max_backoff = 200ms;
  return o;
}

/// The progress value a control program starts from (its tag and first segment).
std::int32_t start_progress(const std::string& script) {
  const std::string call = "write_output_integer_register(24, ";
  const auto at = script.find(call);
  return at == std::string::npos ? -1 : std::stoi(script.substr(at + call.size()));
}

/// The progress the controller last wrote (register 24; 25 counts the messages read).
Progress last_progress(const FakeUrController& fake) {
  Progress last;
  for (const auto& w : fake.register_writes()) {
    if (w.address == 24) last = decode_progress(w.value);
  }
  return last;
}

/// 1 when the control program stopped the arm because its motion link closed or fell silent.
std::size_t stopped_itself(const FakeUrController& fake) {
  for (const auto& m : fake.messages()) {
    if (m.find("the motion link closed or fell silent") != std::string::npos) return 1;
  }
  return 0;
}

int line_count(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

double distance_to_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                           const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double u = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + u * ab - p).norm();
}

/// The planned painted path of one stroke: its waypoints from the first canvas contact to the last.
std::vector<Eigen::Vector3d> contact_polyline(const Segment& seg, const CanvasCalibration& canvas) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& w : seg.waypoints) {
    if (canvas.to_canvas(w.position_mm).z() <= 1e-6) out.push_back(w.position_mm);
  }
  return out;
}

struct PathFigures {
  double max_contact_deviation_mm = 0.0;  ///< painted samples vs. the planned stroke polylines, 3-D
  double max_footprint_deviation_mm = 0.0;  ///< the same in the canvas plane: where paint lands
  double max_waypoint_miss_mm = 0.0;  ///< planned contact waypoints vs. the nearest executed sample
  int contact_samples = 0;
};

bool on_canvas(const CanvasCalibration& canvas, const Eigen::Vector3d& p_mm) {
  const Eigen::Vector3d c = canvas.to_canvas(p_mm);
  return c.z() <= 1e-6 && c.x() >= 0.0 && c.x() <= 300.0 && c.y() >= 0.0 && c.y() <= 200.0;
}

/// Compares what the fake painted (tool on or below the canvas surface, inside it) with the plan.
PathFigures compare_paths(const ExecutionPlan& plan, const CanvasCalibration& canvas,
                          const std::vector<testing::PathSample>& path, int skip_move = -1) {
  // Deviation is measured against each stroke's whole planned polyline (the approach crosses the
  // surface between waypoints); coverage is checked on the waypoints that touch the canvas.
  std::vector<std::vector<Eigen::Vector3d>> lines, contacts;
  for (const auto& seg : plan.segments) {
    if (seg.stroke < 0) continue;
    std::vector<Eigen::Vector3d> all;
    for (const auto& w : seg.waypoints)
      all.push_back(w.position_mm);
    lines.push_back(all);
    contacts.push_back(contact_polyline(seg, canvas));
  }
  PathFigures f;
  for (const auto& s : path) {
    if (!on_canvas(canvas, s.position_mm)) continue;
    f.contact_samples++;
    double best = 1e9, best_plane = 1e9;
    auto flat = [&](const Eigen::Vector3d& p) {
      Eigen::Vector3d c = canvas.to_canvas(p);
      c.z() = 0.0;
      return c;
    };
    for (const auto& line : lines) {
      for (std::size_t i = 0; i + 1 < line.size(); ++i) {
        best = std::min(best, distance_to_segment(s.position_mm, line[i], line[i + 1]));
        best_plane = std::min(
            best_plane, distance_to_segment(flat(s.position_mm), flat(line[i]), flat(line[i + 1])));
      }
    }
    if (s.move != skip_move)
      f.max_contact_deviation_mm = std::max(f.max_contact_deviation_mm, best);
    f.max_footprint_deviation_mm = std::max(f.max_footprint_deviation_mm, best_plane);
  }
  for (const auto& line : contacts) {
    for (const auto& w : line) {
      double best = 1e9;
      for (const auto& s : path) {
        best = std::min(best, (s.position_mm - w).norm());
      }
      f.max_waypoint_miss_mm = std::max(f.max_waypoint_miss_mm, best);
    }
  }
  return f;
}

/// Global move index of waypoint `offset` of segment `segment` in the first program.
int move_index(const ExecutionPlan& plan, int segment, int offset) {
  int n = 0;
  for (int k = 0; k < segment; ++k)
    n += static_cast<int>(plan.segments[static_cast<std::size_t>(k)].waypoints.size());
  return n + offset;
}

int segment_of_stroke(const ExecutionPlan& plan, int stroke) {
  for (std::size_t k = 0; k < plan.segments.size(); ++k) {
    if (plan.segments[k].stroke == stroke) return static_cast<int>(k);
  }
  return -1;
}

std::vector<int> iota_strokes(int n) {
  std::vector<int> v;
  for (int i = 0; i < n; ++i)
    v.push_back(i);
  return v;
}

TEST(UrDriver, StateShowsTheControlProgramItsWatchdogAndTheKeepAliveAge) {
  FakeUrController fake(FakeUrOptions{.time_scale = 10.0});
  UrDriver driver(options_for(fake));
  ASSERT_TRUE(driver.connect().ok());
  EXPECT_EQ(driver.state().control_program.state, "stopped");
  EXPECT_FALSE(driver.state().control_program.watchdog_armed);
  int guarded = 0;
  double oldest_keepalive_s = 0.0;
  ExecuteCallbacks cb;
  cb.on_state = [&](const ArmState& s) {
    if (s.control_program.state != "playing") return;
    ++guarded;
    EXPECT_TRUE(s.control_program.watchdog_armed);
    EXPECT_GE(s.control_program.keepalive_age_s, 0.0);
    oldest_keepalive_s = std::max(oldest_keepalive_s, s.control_program.keepalive_age_s);
  };
  const auto result = driver.execute(test::test_trajectory(2, 1), cb);
  ASSERT_TRUE(result.status.ok()) << result.status.message;
  EXPECT_GT(guarded, 10);
  EXPECT_LT(oldest_keepalive_s, 0.1);  // fed every 20 ms while it plays
}

TEST(UrDriver, PaintsThePlannedPathAndReportsEveryStrokeOnce) {
  FakeUrController fake(FakeUrOptions{.time_scale = 40.0});
  UrDriver driver(options_for(fake));
  ASSERT_TRUE(driver.connect().ok());
  EXPECT_EQ(driver.state().driver_state, DriverState::idle);
  const auto trajectory = test::test_trajectory(10, 2);
  std::vector<int> reported;
  int states = 0;
  ExecuteCallbacks cb;
  cb.on_stroke_done = [&](const StrokeProgress& p) {
    reported.push_back(p.stroke);
    EXPECT_EQ(p.strokes_done, static_cast<int>(reported.size()));
    EXPECT_EQ(p.strokes_total, 10);
  };
  cb.on_state = [&](const ArmState& s) {
    ++states;
    EXPECT_EQ(s.joints_rad.size(), 6u);
  };
  const auto t0 = Clock::now();
  const double sim0 = fake.sim_time();
  const auto result = driver.execute(trajectory, cb);
  ASSERT_TRUE(result.status.ok()) << result.status.message;
  EXPECT_EQ(result.strokes_done, iota_strokes(10));
  EXPECT_EQ(reported, iota_strokes(10));
  EXPECT_EQ(result.reconnects, 0);
  EXPECT_GT(states, 10);
  EXPECT_EQ(driver.state().driver_state, DriverState::idle);

  const auto plan = build_execution_plan(trajectory, test::test_studio());
  const auto figures = compare_paths(plan, test::test_studio().canvas, fake.path());
  EXPECT_GT(figures.contact_samples, 100);
  EXPECT_LE(figures.max_contact_deviation_mm, kTolerance_mm);
  EXPECT_LE(figures.max_footprint_deviation_mm, kTolerance_mm);
  EXPECT_LE(figures.max_waypoint_miss_mm, kTolerance_mm);
  EXPECT_EQ(fake.programs().size(), 1u);
  EXPECT_EQ(fake.moves().size(), plan.waypoint_count());  // every move streamed, none twice
  std::printf(
      "[figures] happy path: %zu segments, max painted deviation %.4f mm (footprint %.4f mm), max "
      "waypoint miss %.4f mm, %.1f s simulated in %.2f s real\n",
      plan.segments.size(), figures.max_contact_deviation_mm, figures.max_footprint_deviation_mm,
      figures.max_waypoint_miss_mm, fake.sim_time() - sim0, seconds_since(t0));
}

// The controller compiles what it is sent before it runs it: the program must not grow with the
// painting. A job of 400 strokes (≈ 4,000 moves, the size of the bundled sample's) is one small
// program whose moves arrive as messages, a window at a time.
TEST(UrDriver, ABigJobIsOneSmallProgramFedItsMovesAWindowAtATime) {
  FakeUrController fake(FakeUrOptions{.time_scale = 400.0});
  auto options = options_for(fake);
  options.script.window_messages = 16;
  UrDriver driver(options);
  ASSERT_TRUE(driver.connect().ok());
  const auto trajectory = test::test_trajectory(400, 3);
  const auto plan = build_execution_plan(trajectory, options.studio);
  const auto result = driver.execute(trajectory, {});
  ASSERT_TRUE(result.status.ok()) << result.status.message;
  EXPECT_EQ(result.strokes_done.size(), 400u);
  ASSERT_EQ(fake.programs().size(), 1u);
  EXPECT_LE(line_count(fake.programs().front()), kMaxScriptLines);
  EXPECT_EQ(fake.moves().size(), plan.waypoint_count());
  EXPECT_LE(fake.max_unread_motion_bytes(), 16 * kMotionMessageBytes);
  std::printf(
      "[figures] big job: %zu moves streamed to a %d-line program, at most %zu bytes "
      "waiting on the controller\n",
      fake.moves().size(), line_count(fake.programs().front()), fake.max_unread_motion_bytes());
}

// A firewall between the arm and the PC: the program cannot connect back for its moves. It halts
// at once, nothing moves, and the error says where it tried to connect.
TEST(UrDriver, AProgramThatCannotConnectBackEndsTheJobNamingTheAddress) {
  FakeUrController fake(FakeUrOptions{.time_scale = 20.0, .block_outgoing = true});
  UrDriver driver(options_for(fake));
  ASSERT_TRUE(driver.connect().ok());
  const auto result = driver.execute(test::test_trajectory(3, 1), {});
  EXPECT_EQ(result.status.code, ErrorCode::controller_error) << result.status.message;
  EXPECT_NE(result.status.message.find("never connected back to 127.0.0.1:"), std::string::npos)
      << result.status.message;
  EXPECT_FALSE(result.motion_unconfirmed) << result.status.message;
  EXPECT_TRUE(result.strokes_done.empty());
  EXPECT_TRUE(fake.moves().empty());
  EXPECT_FALSE(fake.program_running());
}

TEST(UrDriver, PauseHoldsMidStrokeWithin100msAndResumeContinues) {
  // Simulated time = real time here, so the link latency counted in the 100 ms is real
  // milliseconds.
  FakeUrController fake(FakeUrOptions{.time_scale = 1.0});
  UrDriver driver(options_for(fake));
  ASSERT_TRUE(driver.connect().ok());
  const auto studio = test::test_studio();
  const auto trajectory = test::test_trajectory(2, 1, 8, 60.0);
  const auto plan = build_execution_plan(trajectory, studio);
  ExecutionResult result;
  std::thread job([&] { result = driver.execute(trajectory, {}); });

  // Wait until stroke 1 is being painted (tool on the canvas), then pause from this thread.
  const auto deadline = Clock::now() + 20s;
  bool touching = false;
  while (Clock::now() < deadline && !touching) {
    const ArmState s = driver.state();
    touching = s.stroke == 1 && studio.canvas.to_canvas(s.tool_position_mm).z() < 1e-6;
    if (!touching) std::this_thread::sleep_for(1ms);
  }
  ASSERT_TRUE(touching) << "stroke 1 never started";
  std::this_thread::sleep_for(30ms);  // well inside the paint motion
  const double asked = fake.sim_time();
  ASSERT_TRUE(driver.pause().ok());
  std::this_thread::sleep_for(300ms);
  const auto pauses = fake.pauses();
  ASSERT_EQ(pauses.size(), 1u);
  const auto& p = pauses[0];
  ASSERT_GE(p.halted_s, 0.0) << "the arm did not come to rest";
  EXPECT_LE(p.halted_s - p.requested_s, 0.100);  // controller side
  EXPECT_LE(p.halted_s - asked, 0.100);          // from the pause() call, link latency included
  // Held in place on stroke 1's painted path, and the stroke is not acknowledged while paused.
  const auto line = contact_polyline(
      plan.segments[static_cast<std::size_t>(segment_of_stroke(plan, 1))], studio.canvas);
  double off = 1e9;
  for (std::size_t i = 0; i + 1 < line.size(); ++i)
    off = std::min(off, distance_to_segment(p.halted_at_mm, line[i], line[i + 1]));
  EXPECT_LE(off, kTolerance_mm);
  EXPECT_EQ(driver.state().driver_state, DriverState::paused);
  const Eigen::Vector3d held = driver.state().tool_position_mm;
  std::this_thread::sleep_for(100ms);
  EXPECT_LT((driver.state().tool_position_mm - held).norm(), 1e-6);
  EXPECT_EQ(driver.state().stroke, 1);

  ASSERT_TRUE(driver.resume().ok());
  job.join();
  ASSERT_TRUE(result.status.ok()) << result.status.message;
  EXPECT_EQ(result.strokes_done, iota_strokes(2));
  const auto figures = compare_paths(plan, studio.canvas, fake.path());
  EXPECT_LE(figures.max_contact_deviation_mm, kTolerance_mm);
  EXPECT_LE(figures.max_footprint_deviation_mm, kTolerance_mm);
  EXPECT_LE(figures.max_waypoint_miss_mm, kTolerance_mm);
  std::printf(
      "[figures] pause: halted %.1f ms (controller) / %.1f ms (from pause() call) of simulated "
      "time "
      "after the request, %.4f mm off the stroke\n",
      1000 * (p.halted_s - p.requested_s), 1000 * (p.halted_s - asked), off);
}

TEST(UrDriver, PauseRequestedBetweenStrokesHoldsBeforeTheNextStroke) {
  FakeUrController fake(FakeUrOptions{.time_scale = 4.0});
  UrDriver driver(options_for(fake));
  ASSERT_TRUE(driver.connect().ok());
  const auto studio = test::test_studio();
  const auto trajectory = test::test_trajectory(2, 1);
  double paused_at = -1.0;
  std::thread resumer;
  ExecuteCallbacks cb;
  cb.on_stroke_done = [&](const StrokeProgress& p) {
    if (p.stroke != 0) return;
    paused_at = fake.sim_time();
    EXPECT_TRUE(driver.pause().ok());
    resumer = std::thread([&] {
      std::this_thread::sleep_for(300ms);
      EXPECT_TRUE(driver.resume().ok());
    });
  };
  const auto result = driver.execute(trajectory, cb);
  if (resumer.joinable()) resumer.join();
  ASSERT_TRUE(result.status.ok()) << result.status.message;
  const auto pauses = fake.pauses();
  ASSERT_EQ(pauses.size(), 1u);
  // Between the pause and the halt nothing of stroke 1 touched the canvas.
  for (const auto& s : fake.path()) {
    if (s.time_s >= paused_at && s.time_s <= pauses[0].halted_s) {
      EXPECT_GT(studio.canvas.to_canvas(s.position_mm).z(), 1.0)
          << "stroke 1 began before the pause held";
    }
  }
  EXPECT_LE(pauses[0].halted_s - pauses[0].requested_s, 0.100);
}

TEST(UrDriver, DroppedLinkMidStrokeReconnectsAndPaintsEveryStrokeOnce) {
  FakeUrController fake(FakeUrOptions{.time_scale = 40.0});
  UrDriver driver(options_for(fake));
  ASSERT_TRUE(driver.connect().ok());
  const auto studio = test::test_studio();
  const auto trajectory = test::test_trajectory(6, 2);
  const auto plan = build_execution_plan(trajectory, studio);
  const int seg = segment_of_stroke(plan, 2);
  // Waypoint 4 of the stroke segment is inside the paint polyline (travel, approach end, paint …).
  fake.set_fault({FaultKind::drop_links, move_index(plan, seg, 4), 0.5, 150});
  std::vector<int> reported;
  ExecuteCallbacks cb;
  cb.on_stroke_done = [&](const StrokeProgress& p) { reported.push_back(p.stroke); };
  const auto result = driver.execute(trajectory, cb);
  ASSERT_TRUE(result.status.ok()) << result.status.message;
  EXPECT_EQ(fake.fault_count(), 1);
  EXPECT_GE(result.reconnects, 1);
  EXPECT_EQ(result.strokes_done, iota_strokes(6));
  EXPECT_EQ(reported, iota_strokes(6));
  // The fault struck mid-stroke. The controller kept running its program through the outage (as
  // a real one does) until its watchdog or the driver, back, stopped it: the second program
  // resumes at the first segment not acknowledged by then — the interrupted stroke or a later
  // one — and repaints it from its start.
  const auto programs = fake.programs();
  ASSERT_EQ(programs.size(), 2u);
  const int resumed = decode_progress(start_progress(programs[1])).segments_done;
  EXPECT_GE(resumed, seg);
  // The second program's first move backs the brush off along its own axis.
  const auto moves = fake.moves();
  const auto lift = std::find_if(moves.begin(), moves.end(),
                                 [](const testing::ExecutedMove& m) { return m.program == 2; });
  ASSERT_NE(lift, moves.end());
  EXPECT_NEAR((lift->target_mm - lift->start_mm).norm(), UrScriptOptions{}.resume_lift_mm, 1e-6);
  const auto line =
      contact_polyline(plan.segments[static_cast<std::size_t>(resumed)], studio.canvas);
  double first_point_miss = line.empty() ? 0.0 : 1e9;
  for (const auto& s : fake.path()) {
    if (s.program == 2 && !line.empty())
      first_point_miss = std::min(first_point_miss, (s.position_mm - line.front()).norm());
  }
  EXPECT_LE(first_point_miss, kTolerance_mm);
  // The recovery lift rises straight off the interrupted point: it is excluded from the 3-D figure
  // (it leaves the planned polyline along the canvas normal) but not from the footprint figure.
  int lift_move = -1;
  for (const auto& m : fake.moves()) {
    if (m.program == 2) {
      lift_move = m.index;
      break;
    }
  }
  const auto figures = compare_paths(plan, studio.canvas, fake.path(), lift_move);
  EXPECT_LE(figures.max_contact_deviation_mm, kTolerance_mm);
  EXPECT_LE(figures.max_footprint_deviation_mm, kTolerance_mm);
  EXPECT_LE(figures.max_waypoint_miss_mm, kTolerance_mm);
  std::printf(
      "[figures] dropped link: %d reconnect(s), resumed at segment %d, max painted deviation %.4f "
      "mm "
      "(footprint %.4f mm)\n",
      result.reconnects, resumed, figures.max_contact_deviation_mm,
      figures.max_footprint_deviation_mm);
}

TEST(UrDriver, ProtectiveStopEndsTheJobWithTheCanvasStateKept) {
  FakeUrController fake(FakeUrOptions{.time_scale = 40.0});
  UrDriver driver(options_for(fake));
  ASSERT_TRUE(driver.connect().ok());
  const auto trajectory = test::test_trajectory(4, 1);
  const auto plan = build_execution_plan(trajectory, test::test_studio());
  fake.set_fault(
      {FaultKind::protective_stop, move_index(plan, segment_of_stroke(plan, 2), 4), 0.5, 0});
  const auto result = driver.execute(trajectory, {});
  EXPECT_EQ(result.status.code, ErrorCode::protective_stop) << result.status.message;
  EXPECT_NE(result.status.message.find("2 strokes are on the canvas"), std::string::npos)
      << result.status.message;
  EXPECT_EQ(result.strokes_done, iota_strokes(2));
  EXPECT_EQ(driver.state().driver_state, DriverState::faulted);
  // A new connect reports the stop instead of painting blindly.
  const Status again = driver.connect();
  EXPECT_EQ(again.code, ErrorCode::protective_stop) << again.message;
}

TEST(UrDriver, EmergencyStopIsReportedAsSuch) {
  FakeUrController fake(FakeUrOptions{.time_scale = 40.0});
  UrDriver driver(options_for(fake));
  ASSERT_TRUE(driver.connect().ok());
  const auto trajectory = test::test_trajectory(3, 1);
  const auto plan = build_execution_plan(trajectory, test::test_studio());
  fake.set_fault(
      {FaultKind::emergency_stop, move_index(plan, segment_of_stroke(plan, 1), 3), 0.2, 0});
  const auto result = driver.execute(trajectory, {});
  EXPECT_EQ(result.status.code, ErrorCode::emergency_stop) << result.status.message;
  EXPECT_EQ(result.strokes_done, iota_strokes(1));
}

TEST(UrDriver, AnEmergencyStopIsNamedWhicheverFieldReachesRtdeFirst) {
  for (const bool runtime_first : {true, false}) {
    FakeUrController fake(FakeUrOptions{.time_scale = 40.0});
    UrDriver driver(options_for(fake));
    ASSERT_TRUE(driver.connect().ok());
    const auto trajectory = test::test_trajectory(3, 1);
    const auto plan = build_execution_plan(trajectory, test::test_studio());
    testing::FaultTrigger fault{FaultKind::emergency_stop,
                                move_index(plan, segment_of_stroke(plan, 1), 3), 0.2, 0};
    fault.field_lag_ms = 60;  // several RTDE samples apart
    fault.runtime_first = runtime_first;
    fake.set_fault(fault);
    const auto result = driver.execute(trajectory, {});
    EXPECT_EQ(result.status.code, ErrorCode::emergency_stop)
        << (runtime_first ? "program end first: " : "safety mode first: ") << result.status.message;
    EXPECT_EQ(result.strokes_done, iota_strokes(1));
    EXPECT_FALSE(result.motion_unconfirmed) << result.status.message;
    std::this_thread::sleep_for(100ms);
    EXPECT_FALSE(fake.program_running());
  }
}

TEST(UrDriver, AnIdleArmBetweenTwoJobsNeedsNoReconnect) {
  // A controller drops an RTDE client that stops reading (the fake: once ~200 packages back up).
  // The driver reads from connect to disconnect, so a minute of idle controller time (3 s real at
  // time_scale 20) between two jobs costs no reconnect, no new subscription and no resend.
  FakeUrController fake(FakeUrOptions{.time_scale = 20.0});
  UrDriver driver(options_for(fake));
  ASSERT_TRUE(driver.connect().ok());
  const auto first = driver.execute(test::test_trajectory(2, 1), {});
  ASSERT_TRUE(first.status.ok()) << first.status.message;
  const double idle_from = fake.sim_time();
  const double controller_time_before = driver.state().controller_time_s;
  std::this_thread::sleep_for(3s);
  const double idle_s = fake.sim_time() - idle_from;
  EXPECT_GE(idle_s, 55.0);
  // The state kept up with the controller while nothing ran.
  EXPECT_GT(driver.state().controller_time_s, controller_time_before + 0.9 * idle_s);
  EXPECT_TRUE(driver.refresh_state().ok());
  const auto second = driver.execute(test::test_trajectory(2, 1), {});
  ASSERT_TRUE(second.status.ok()) << second.status.message;
  EXPECT_EQ(second.reconnects, 0);
  EXPECT_EQ(fake.rtde_clients_dropped(), 0);
  EXPECT_EQ(fake.rtde_connections(), 1);  // one subscription from connect to the end
  EXPECT_EQ(fake.programs().size(), 2u);  // one program per job, none re-sent
  std::printf(
      "[figures] idle %.0f s of controller time between two jobs: %d reconnects, %d RTDE "
      "subscriptions, %d dropped\n",
      idle_s, second.reconnects, fake.rtde_connections(), fake.rtde_clients_dropped());
}

TEST(UrDriver, StopEndsTheJobAndTheProgram) {
  FakeUrController fake(FakeUrOptions{.time_scale = 4.0});
  UrDriver driver(options_for(fake));
  ASSERT_TRUE(driver.connect().ok());
  ExecutionResult result;
  std::thread job([&] { result = driver.execute(test::test_trajectory(6, 1), {}); });
  while (driver.state().completed_segments < 2)
    std::this_thread::sleep_for(2ms);
  EXPECT_TRUE(driver.stop().ok());
  job.join();
  EXPECT_EQ(result.status.code, ErrorCode::preempted);
  EXPECT_LT(result.strokes_done.size(), 6u);
  const auto cmds = fake.dashboard_commands();
  EXPECT_NE(std::find(cmds.begin(), cmds.end(), "stop"), cmds.end());
}

// Supervision: every end of a job other than its completion leaves the arm confirmed at rest by
// the controller, or says plainly that it could not be.

TEST(UrDriver, CancelWhileTheDashboardRefusesStopsTheArmOnAFreshSession) {
  FakeUrController fake(FakeUrOptions{.time_scale = 4.0});
  fake.set_remote_control(false);
  auto options = options_for(fake);
  options.script.watchdog_hz = 0.05;  // 20 s: the driver's own stop is under test, not the watchdog
  UrDriver driver(options);
  // Connected in local mode (the Dashboard session remembers it), then switched to remote.
  ASSERT_TRUE(driver.connect().ok());
  fake.set_remote_control(true);
  ExecutionResult result;
  std::thread job([&] { result = driver.execute(test::test_trajectory(6, 1), {}); });
  while (driver.state().completed_segments < 2)
    std::this_thread::sleep_for(2ms);
  (void)driver.stop();  // refused on the old session; the job loop does not take that for a stop
  job.join();
  EXPECT_EQ(result.status.code, ErrorCode::preempted) << result.status.message;
  EXPECT_FALSE(result.motion_unconfirmed) << result.status.message;
  EXPECT_FALSE(fake.program_running());
  EXPECT_LT(result.strokes_done.size(), 6u);
  // What the record says was painted is what the controller acknowledged: no stroke after.
  const int acked = last_progress(fake).segments_done;
  const auto plan = build_execution_plan(test::test_trajectory(6, 1), test::test_studio());
  int strokes = 0;
  for (int k = 0; k < acked; ++k)
    strokes += plan.segments[static_cast<std::size_t>(k)].stroke >= 0 ? 1 : 0;
  EXPECT_EQ(static_cast<int>(result.strokes_done.size()), strokes);
  // The refusal was met with a fresh session: two stops after the refused one.
  const auto cmds = fake.dashboard_commands();
  EXPECT_GE(std::count(cmds.begin(), cmds.end(), "stop"), 3);
  EXPECT_NE(std::find(cmds.begin(), cmds.end(), "is in remote control"), cmds.end());
}

TEST(UrDriver, ALinkLostBeyondTheRetryBudgetEndsWithTheArmConfirmedStopped) {
  FakeUrController fake(FakeUrOptions{.time_scale = 4.0});
  auto options = options_for(fake);
  options.reconnect_attempts = 2;  // spent long before the outage ends
  options.stop_confirm_timeout = 4000ms;
  UrDriver driver(options);
  ASSERT_TRUE(driver.connect().ok());
  const auto plan = build_execution_plan(test::test_trajectory(6, 1), test::test_studio());
  fake.set_fault(
      {FaultKind::drop_links, move_index(plan, segment_of_stroke(plan, 1), 3), 0.5, 1500});
  const auto result = driver.execute(test::test_trajectory(6, 1), {});
  EXPECT_EQ(result.status.code, ErrorCode::connection_failed) << result.status.message;
  // The program stopped the arm by itself — its watchdog when the keep-alive stopped, or its
  // motion link closing, whichever came first; the driver, back when the outage ended, confirmed
  // it from RTDE.
  EXPECT_GE(fake.watchdog_trips().size() + stopped_itself(fake), 1u);
  EXPECT_FALSE(fake.program_running());
  EXPECT_FALSE(result.motion_unconfirmed) << result.status.message;
  int strokes = 0;
  for (int k = 0; k < last_progress(fake).segments_done; ++k)
    strokes += plan.segments[static_cast<std::size_t>(k)].stroke >= 0 ? 1 : 0;
  EXPECT_EQ(static_cast<int>(result.strokes_done.size()), strokes);
}

TEST(UrDriver, AnOutageLongerThanTheConfirmationSaysTheArmMayStillBeMoving) {
  FakeUrController fake(FakeUrOptions{.time_scale = 4.0});
  auto options = options_for(fake);
  options.reconnect_attempts = 2;
  options.stop_confirm_timeout = 600ms;
  UrDriver driver(options);
  ASSERT_TRUE(driver.connect().ok());
  const auto plan = build_execution_plan(test::test_trajectory(6, 1), test::test_studio());
  fake.set_fault(
      {FaultKind::drop_links, move_index(plan, segment_of_stroke(plan, 1), 3), 0.5, 5000});
  const auto result = driver.execute(test::test_trajectory(6, 1), {});
  EXPECT_EQ(result.status.code, ErrorCode::connection_failed) << result.status.message;
  // Nothing from the controller to go by: the driver must not pretend (the fake's watchdog did
  // stop it, as a real controller's would).
  EXPECT_TRUE(result.motion_unconfirmed);
  EXPECT_EQ(result.status.message.rfind("the arm may still be moving: check the pendant", 0), 0u)
      << result.status.message;
  EXPECT_FALSE(fake.program_running());
}

TEST(UrDriver, TheWatchdogStopsTheArmWithinHalfASecondOfASilentDriver) {
  // A driver that stops talking mid-job — hung, or its process killed — stops feeding the
  // keep-alive; the program's watchdog (4 Hz) stops the arm on the controller by itself.
  FakeUrController fake(FakeUrOptions{.time_scale = 2.0});
  UrDriver driver(options_for(fake));
  ASSERT_TRUE(driver.connect().ok());
  double silent_for_s = -1.0;
  ExecuteCallbacks cb;
  cb.on_stroke_done = [&](const StrokeProgress& p) {
    if (p.stroke != 1) return;
    const auto silent_since = Clock::now();  // no keep-alive is written while this blocks
    while (fake.program_running() && seconds_since(silent_since) < 3.0)
      std::this_thread::sleep_for(5ms);
    silent_for_s = seconds_since(silent_since);
  };
  const auto result = driver.execute(test::test_trajectory(6, 1), cb);
  ASSERT_GE(silent_for_s, 0.0);
  EXPECT_LE(silent_for_s, 0.5) << "the arm kept moving without its driver";
  EXPECT_EQ(fake.watchdog_trips().size(), 1u);
  EXPECT_FALSE(result.status.ok());
  EXPECT_FALSE(result.motion_unconfirmed) << result.status.message;
  EXPECT_NE(fake.input_register(24), 0);  // the keep-alive was being written before
  std::printf("[figures] watchdog: the arm stopped %.0f ms after the driver fell silent\n",
              1000 * silent_for_s);
}

TEST(UrDriver, AStartTimeoutStopsTheProgramWhenItStartsLate) {
  // A program that compiles for longer than the start timeout starts after the job gave up.
  FakeUrController fake(FakeUrOptions{.time_scale = 4.0, .compile_ms_per_kb = 400.0});
  auto options = options_for(fake);
  options.program_start_timeout = 500ms;
  options.script.watchdog_hz = 0.05;  // 20 s: the driver's own watch is under test
  UrDriver driver(options);
  ASSERT_TRUE(driver.connect().ok());
  const auto trajectory = test::test_trajectory(12, 1);
  const auto result = driver.execute(trajectory, {});
  const auto programs = fake.programs();
  ASSERT_FALSE(programs.empty());
  ASSERT_GT(programs.front().size() * 400 / 1024, 500u) << "the program compiles too fast";
  EXPECT_EQ(result.status.code, ErrorCode::controller_error) << result.status.message;
  EXPECT_NE(result.status.message.find("did not start within"), std::string::npos);
  EXPECT_FALSE(result.motion_unconfirmed) << result.status.message;
  std::this_thread::sleep_for(300ms);
  EXPECT_FALSE(fake.program_running()) << "the late start was left running";
}

TEST(UrDriver, WrongProtocolVersionIsAClearError) {
  FakeUrController fake;
  fake.set_rtde_behaviour({.refuse_protocol_version = true});
  UrDriver driver(options_for(fake));
  const Status s = driver.connect();
  EXPECT_EQ(s.code, ErrorCode::protocol_error);
  EXPECT_NE(s.message.find("protocol version 2"), std::string::npos) << s.message;
  EXPECT_EQ(driver.state().driver_state, DriverState::disconnected);
}

TEST(UrDriver, GarbledHandshakeIsAClearError) {
  FakeUrController fake;
  fake.set_rtde_behaviour({.garble_handshake = true});
  UrDriver driver(options_for(fake));
  const auto t0 = Clock::now();
  const Status s = driver.connect();
  EXPECT_EQ(s.code, ErrorCode::protocol_error) << s.message;
  EXPECT_NE(s.message.find("RTDE"), std::string::npos) << s.message;
  EXPECT_LT(seconds_since(t0), 5.0);  // hang guard, not a speed figure
}

TEST(UrDriver, GarbledStreamDuringAJobEndsWithProtocolError) {
  FakeUrController fake(FakeUrOptions{.time_scale = 20.0});
  UrDriver driver(options_for(fake));
  ASSERT_TRUE(driver.connect().ok());
  fake.set_rtde_behaviour({.garble_stream = true});
  const auto t0 = Clock::now();
  const auto result = driver.execute(test::test_trajectory(3, 1), {});
  EXPECT_EQ(result.status.code, ErrorCode::protocol_error) << result.status.message;
  EXPECT_NE(result.status.message.find("smaller than its 3-byte header"), std::string::npos)
      << result.status.message;
  EXPECT_LT(seconds_since(t0), 10.0);  // bounded by reconnect_attempts × (backoff + timeout)
  std::printf("[figures] garbled stream: gave up after %.2f s real\n", seconds_since(t0));
}

TEST(UrDriver, SilentPeerTimesOutWithinTheTimeout) {
  FakeUrController fake;
  fake.set_silent(true);
  UrDriver driver(options_for(fake));
  const auto t0 = Clock::now();
  const Status s = driver.connect();
  const double took = seconds_since(t0);
  EXPECT_EQ(s.code, ErrorCode::timeout) << s.message;
  EXPECT_NE(s.message.find("dashboard"), std::string::npos) << s.message;
  EXPECT_LT(took, 5.0);  // hang guard
  std::printf("[figures] silent peer: timeout reported after %.3f s (io_timeout 1 s)\n", took);
}

TEST(UrDriver, SlowButTimelyFramesStillPaint) {
  FakeUrController fake(FakeUrOptions{.time_scale = 20.0});
  UrDriver driver(options_for(fake));
  ASSERT_TRUE(driver.connect().ok());
  fake.set_rtde_behaviour({.frame_period_ms = 60});
  const auto result = driver.execute(test::test_trajectory(2, 1), {});
  ASSERT_TRUE(result.status.ok()) << result.status.message;
  EXPECT_EQ(result.strokes_done, iota_strokes(2));
}

TEST(UrDriver, FramesSlowerThanTheTimeoutEndInATimeout) {
  FakeUrController fake(FakeUrOptions{.time_scale = 20.0});
  auto options = options_for(fake);
  options.reconnect_attempts = 2;
  UrDriver driver(options);
  ASSERT_TRUE(driver.connect().ok());
  fake.set_rtde_behaviour({.frame_period_ms = 3000});
  const auto t0 = Clock::now();
  const auto result = driver.execute(test::test_trajectory(2, 1), {});
  EXPECT_EQ(result.status.code, ErrorCode::timeout) << result.status.message;
  EXPECT_LT(seconds_since(t0), 10.0);
}

TEST(UrDriver, RefusesUnreachableTrajectories) {
  FakeUrController fake;
  auto options = options_for(fake);
  options.capabilities.reach_mm = 300.0;
  UrDriver driver(options);
  ASSERT_TRUE(driver.connect().ok());
  const auto result = driver.execute(test::test_trajectory(1, 1), {});
  EXPECT_EQ(result.status.code, ErrorCode::invalid_goal);
  EXPECT_NE(result.status.message.find("reach_mm"), std::string::npos);
  EXPECT_TRUE(fake.programs().empty());
}

}  // namespace
}  // namespace easel::robot
