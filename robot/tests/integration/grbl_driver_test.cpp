// GrblDriver against the fake GRBL over real TCP: jobs, the RX buffer never overflowed, settings
// and travel checks, alarms, homing and unlock, pause/resume/stop confirmed by status reports, a
// link dropped mid-job. Timings are printed as [figures], never asserted.

#include "easel/robot/grbl_driver.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <thread>

#include "../test_scenes.hpp"
#include "easel/robot/make_driver.hpp"
#include "easel/robot/testing/fake_grbl.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::robot {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using testing::FakeGrbl;
using testing::FakeGrblOptions;

FakeGrblOptions fake_options(double time_scale) {
  FakeGrblOptions o;
  o.time_scale = time_scale;
  return o;
}

GrblDriverOptions options_for(const FakeGrbl& fake) {
  GrblDriverOptions o;
  o.host = "127.0.0.1";
  o.port = fake.port();
  o.studio = test::plotter_studio();
  o.reconnect_backoff = 50ms;
  return o;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

/// The first event `what` at or after `from`.
std::optional<Clock::time_point> event_after(const FakeGrbl& fake, const std::string& what,
                                             Clock::time_point from) {
  for (const auto& e : fake.events()) {
    if (e.what == what && e.at >= from) return e.at;
  }
  return std::nullopt;
}

void expect_no_violation(const FakeGrbl& fake) {
  const auto v = fake.violations();
  EXPECT_TRUE(v.empty()) << v.front();
  EXPECT_LE(fake.max_rx_fill(), 128u);
}

TEST(GrblDriver, PaintsEveryStrokeOfThePlanWithoutOverflowingTheRxBuffer) {
  FakeGrblOptions fo = fake_options(40.0);
  fo.settings[10] = 0;  // WPos reports: the driver adds WCO itself
  fo.work_offset_mm = Eigen::Vector3d(-100.0, -50.0, -10.0);
  FakeGrbl fake(fo);
  GrblDriver driver(options_for(fake));
  ASSERT_TRUE(driver.connect().ok());
  EXPECT_EQ(driver.settings().get(130), 400.0);
  EXPECT_NEAR(driver.capabilities().max_tool_speed_mm_s, 100.0, 1e-9);  // $110 6000 mm/min

  const planning::Trajectory t = test::test_trajectory(10, 2);
  std::vector<int> reported;
  int states = 0;
  ExecuteCallbacks cb;
  cb.on_stroke_done = [&](const StrokeProgress& p) { reported.push_back(p.stroke); };
  cb.on_state = [&](const ArmState&) { ++states; };
  const auto start = Clock::now();
  const ExecutionResult r = driver.execute(t, cb);
  const double real_s = std::chrono::duration<double>(Clock::now() - start).count();
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_EQ(reported, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_EQ(r.strokes_done, reported);
  EXPECT_GT(states, 0);
  expect_no_violation(fake);

  // Every planned waypoint is where a finished move of the machine ended.
  const ExecutionPlan plan = build_execution_plan(t, test::plotter_studio());
  const auto moves = fake.moves();
  double worst = 0.0;
  for (const auto& seg : plan.segments) {
    for (const auto& w : seg.waypoints) {
      double best = 1e9;
      for (const auto& m : moves)
        if (m.completed) best = std::min(best, (m.to_mm - w.position_mm).norm());
      worst = std::max(worst, best);
    }
  }
  EXPECT_LT(worst, 1e-3);
  EXPECT_TRUE(driver.state().tool_position_mm.isApprox(fake.position_mm(), 1e-6));
  EXPECT_EQ(driver.state().driver_state, DriverState::idle);
  std::size_t bytes = 0;
  for (const auto& l : fake.lines())
    bytes += l.size() + 1;
  std::printf(
      "[figures] GRBL job: 10 strokes, %zu segments, %zu lines, %zu bytes; RX buffer at most %zu "
      "of "
      "128 bytes; worst waypoint miss %.4f mm; %.1f s simulated in %.2f s real\n",
      plan.segments.size(), fake.lines().size(), bytes, fake.max_rx_fill(), worst,
      fake.sim_time_s(), real_s);
}

TEST(GrblDriver, PaintsOverASerialDeviceOpenedRawWithTermios) {
  FakeGrblOptions fo = fake_options(40.0);
  fo.serial_pty = true;  // a pseudo-terminal stands in for /dev/ttyUSB0
  FakeGrbl fake(fo);
  DriverOptions options;
  options.studio = test::plotter_studio();
  auto driver = make_driver("grbl://" + fake.device() + "?baud=115200", options);
  ASSERT_TRUE(driver->connect().ok());
  const ExecutionResult r = driver->execute(test::test_trajectory(3, 1), {});
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_EQ(r.strokes_done, (std::vector<int>{0, 1, 2}));
  expect_no_violation(fake);
}

TEST(GrblDriver, TheBundledPlotterStudioFitsTheSettingsItsDocsGive) {
  FakeGrblOptions fo = fake_options(40.0);
  fo.settings = {{130, 600.0}, {131, 450.0}, {132, 80.0}};  // docs/robot.md, "GRBL"
  FakeGrbl fake(fo);
  const auto studio = easel::testing::source_dir() / "assets/grbl/plotter-studio.json";
  auto driver = make_driver("grbl+tcp://127.0.0.1:" + std::to_string(fake.port()) +
                            "?studio=" + studio.string());
  const Status connected = driver->connect();
  ASSERT_TRUE(connected.ok()) << connected.message;
  const ExecutionResult r = driver->execute(test::test_trajectory(4, 3), {});
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_EQ(r.strokes_done.size(), 4u);
  expect_no_violation(fake);
}

TEST(GrblDriver, ConnectRefusesAStudioOutsideTheMachinesTravel) {
  FakeGrblOptions fo = fake_options(20.0);
  fo.settings[132] = 50.0;  // the canvas is at Z = -60
  FakeGrbl fake(fo);
  GrblDriver driver(options_for(fake));
  const Status s = driver.connect();
  EXPECT_EQ(s.code, ErrorCode::controller_error);
  EXPECT_TRUE(contains(s.message, "outside the machine's Z travel [-50.000, 0.000] ($132)"))
      << s.message;
}

TEST(GrblDriver, ConnectRefusesInchesAndCoarseSteps) {
  {
    FakeGrblOptions fo = fake_options(20.0);
    fo.settings[13] = 1;
    FakeGrbl fake(fo);
    GrblDriver driver(options_for(fake));
    EXPECT_TRUE(contains(driver.connect().message, "$13=1"));
  }
  FakeGrblOptions fo = fake_options(20.0);
  fo.settings[101] = 4;  // 0.25 mm per step
  FakeGrbl fake(fo);
  GrblDriver driver(options_for(fake));
  const Status s = driver.connect();
  EXPECT_TRUE(contains(s.message, "$101=4.000")) << s.message;
}

TEST(GrblDriver, AnAlarmIsClearedOnlyOnRequest) {
  FakeGrblOptions fo = fake_options(20.0);
  fo.start_in_alarm = true;
  FakeGrbl fake(fo);
  {
    GrblDriver driver(options_for(fake));
    const Status s = driver.connect();
    EXPECT_EQ(s.code, ErrorCode::controller_error);
    EXPECT_TRUE(contains(s.message, "GRBL is in alarm")) << s.message;
    EXPECT_TRUE(contains(s.message, "unlock=1")) << s.message;
  }
  const auto lines = fake.lines();
  EXPECT_EQ(std::count(lines.begin(), lines.end(), "$X"), 0);
  GrblDriverOptions o = options_for(fake);
  o.unlock = true;
  GrblDriver driver(o);
  ASSERT_TRUE(driver.connect().ok());
  const auto after = fake.lines();
  EXPECT_EQ(std::count(after.begin(), after.end(), "$X"), 1);
  EXPECT_EQ(fake.state(), "Idle");
}

TEST(GrblDriver, HomesWhenConfiguredAndRefusesHomingThatIsNotEnabled) {
  {
    FakeGrbl fake(fake_options(20.0));  // $22=0
    GrblDriverOptions o = options_for(fake);
    o.home = true;
    GrblDriver driver(o);
    EXPECT_TRUE(contains(driver.connect().message, "$22=1")) << "homing is disabled";
  }
  FakeGrblOptions fo = fake_options(20.0);
  fo.settings[22] = 1;
  fo.start_in_alarm = true;  // GRBL powers up locked when homing is enabled
  fo.start_mm = Eigen::Vector3d(-120, -80, -30);
  FakeGrbl fake(fo);
  GrblDriverOptions o = options_for(fake);
  o.home = true;
  GrblDriver driver(o);
  ASSERT_TRUE(driver.connect().ok());
  const auto lines = fake.lines();
  EXPECT_EQ(std::count(lines.begin(), lines.end(), "$H"), 1);
  EXPECT_EQ(std::count(lines.begin(), lines.end(), "$X"), 0);
  EXPECT_TRUE(fake.position_mm().isZero());
}

TEST(GrblDriver, APlanOutsideTheTravelIsRefusedBeforeAnythingMoves) {
  FakeGrbl fake(fake_options(20.0));
  GrblDriverOptions o = options_for(fake);
  o.studio.canvas.origin_mm.x() = -440.0;  // the canvas's left edge beyond X travel 400
  o.studio.canvas_width_mm = 0.0;          // (so that connect's studio check lets it through)
  GrblDriver driver(o);
  ASSERT_TRUE(driver.connect().ok());
  const ExecutionResult r = driver.execute(test::test_trajectory(2, 1), {});
  EXPECT_EQ(r.status.code, ErrorCode::invalid_goal);
  EXPECT_TRUE(contains(r.status.message, "outside the machine's X travel")) << r.status.message;
  EXPECT_TRUE(fake.moves().empty());
}

TEST(GrblDriver, PauseHoldsWithinAStatusReportAndResumeFinishesTheJob) {
  FakeGrbl fake(fake_options(1.0));  // real milliseconds
  GrblDriver driver(options_for(fake));
  ASSERT_TRUE(driver.connect().ok());
  const planning::Trajectory t = test::test_trajectory(2, 1, 8, 60.0);
  std::atomic<int> done{0};
  ExecuteCallbacks cb;
  cb.on_stroke_done = [&](const StrokeProgress&) { ++done; };
  ExecutionResult r;
  std::thread job([&] { r = driver.execute(t, cb); });
  while (fake.state() != "Run" || fake.sim_time_s() < 1.0)
    std::this_thread::sleep_for(1ms);
  const auto asked = Clock::now();
  ASSERT_TRUE(driver.pause().ok());
  while (driver.state().driver_state != DriverState::paused &&
         ms_between(asked, Clock::now()) < 2000)
    std::this_thread::sleep_for(1ms);
  const auto confirmed = Clock::now();
  EXPECT_EQ(driver.state().driver_state, DriverState::paused);
  EXPECT_EQ(driver.state().control_program.state, "paused");
  const Eigen::Vector3d held = fake.position_mm();
  const int strokes = done;
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(fake.state(), "Hold:0");
  EXPECT_TRUE(fake.position_mm().isApprox(held, 1e-9));
  EXPECT_EQ(done.load(), strokes);  // nothing is acknowledged while held
  const auto resume_asked = Clock::now();
  ASSERT_TRUE(driver.resume().ok());
  std::this_thread::sleep_for(20ms);
  fake.set_time_scale(40.0);  // measured: the rest of the job may run fast
  job.join();
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_EQ(r.strokes_done, (std::vector<int>{0, 1}));
  const auto hold = event_after(fake, "feed_hold", asked);
  const auto still = event_after(fake, "hold_complete", asked);
  const auto resumed = event_after(fake, "cycle_start", resume_asked);
  ASSERT_TRUE(hold && still && resumed);
  std::printf(
      "[figures] GRBL pause at 1x: '!' at the fake %.2f ms after pause(), at rest (Hold:0) %.1f "
      "ms after, driver reports paused %.1f ms after; '~' at the fake %.2f ms after resume()\n",
      ms_between(asked, *hold), ms_between(asked, *still), ms_between(asked, confirmed),
      ms_between(resume_asked, *resumed));
}

// A pause (or a stop) from another thread may come as the job ends: a `!` after the last line
// would leave an Idle machine in Hold:0, and the next job would be refused. The driver closes the
// job to requests before its last report and releases a hold that raced it.
TEST(GrblDriver, APauseAsTheJobEndsLeavesTheMachineIdleForTheNextJob) {
  FakeGrbl fake(fake_options(40.0));
  GrblDriver driver(options_for(fake));
  ASSERT_TRUE(driver.connect().ok());
  const planning::Trajectory t = test::test_trajectory(2, 1, 8, 60.0);
  bool paused_last = false;
  ExecuteCallbacks cb;
  cb.on_stroke_done = [&](const StrokeProgress& p) {
    // The last stroke's closing dwell is the job's last line: every line is answered here.
    if (p.strokes_done == p.strokes_total) paused_last = driver.pause().ok();
  };
  const ExecutionResult r = driver.execute(t, cb);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_TRUE(paused_last) << "the pause reached the machine";
  EXPECT_TRUE(event_after(fake, "feed_hold", Clock::time_point{}).has_value());
  EXPECT_EQ(fake.state(), "Idle");
  EXPECT_EQ(driver.state().driver_state, DriverState::idle);
  EXPECT_FALSE(driver.pause().ok()) << "no job runs";
  EXPECT_FALSE(driver.resume().ok()) << "no job runs";
  const ExecutionResult again = driver.execute(t, {});
  EXPECT_TRUE(again.status.ok()) << again.status.message;
  expect_no_violation(fake);
}

TEST(GrblDriver, StopIsConfirmedIdleAfterHoldAndResetAndFlushesTheQueue) {
  FakeGrbl fake(fake_options(1.0));
  GrblDriver driver(options_for(fake));
  ASSERT_TRUE(driver.connect().ok());
  ExecutionResult r;
  std::thread job([&] { r = driver.execute(test::test_trajectory(3, 1, 8, 60.0), {}); });
  while (fake.state() != "Run" || fake.sim_time_s() < 1.0)
    std::this_thread::sleep_for(1ms);
  const auto asked = Clock::now();
  ASSERT_TRUE(driver.stop().ok());
  job.join();
  const auto returned = Clock::now();
  EXPECT_EQ(r.status.code, ErrorCode::preempted);
  EXPECT_FALSE(r.motion_unconfirmed);
  EXPECT_TRUE(contains(r.status.message, "confirmed Idle")) << r.status.message;
  EXPECT_EQ(fake.state(), "Idle");
  const std::size_t moves = fake.moves().size();
  const Eigen::Vector3d at = fake.position_mm();
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(fake.moves().size(), moves);  // nothing was left queued
  EXPECT_TRUE(fake.position_mm().isApprox(at, 1e-9));
  bool alarm3 = false;
  for (const auto& e : fake.events())
    alarm3 = alarm3 || e.what == "alarm:3";
  EXPECT_FALSE(alarm3) << "the reset came before the hold was complete";
  EXPECT_EQ(driver.state().driver_state, DriverState::idle);
  const auto still = event_after(fake, "hold_complete", asked);
  const auto reset = event_after(fake, "reset", asked);
  ASSERT_TRUE(still && reset);
  std::printf(
      "[figures] GRBL stop at 1x: at rest %.1f ms after stop(), soft reset %.1f ms after, "
      "execute() returned preempted (Idle confirmed) %.1f ms after\n",
      ms_between(asked, *still), ms_between(asked, *reset), ms_between(asked, returned));
  // The next job starts from there.
  fake.set_time_scale(40.0);
  const ExecutionResult again = driver.execute(test::test_trajectory(1, 1), {});
  EXPECT_TRUE(again.status.ok()) << again.status.message;
}

TEST(GrblDriver, AStopTheControllerDoesNotConfirmSaysSo) {
  FakeGrbl fake(fake_options(1.0));
  GrblDriverOptions o = options_for(fake);
  o.stop_confirm_timeout = 300ms;
  GrblDriver driver(o);
  ASSERT_TRUE(driver.connect().ok());
  ExecutionResult r;
  std::thread job([&] { r = driver.execute(test::test_trajectory(3, 1, 8, 60.0), {}); });
  while (fake.state() != "Run")
    std::this_thread::sleep_for(1ms);
  fake.set_silent(true);
  ASSERT_TRUE(driver.stop().ok());
  job.join();
  EXPECT_EQ(r.status.code, ErrorCode::preempted);
  EXPECT_TRUE(r.motion_unconfirmed);
  EXPECT_EQ(r.status.message.rfind("the arm may still be moving: check the machine", 0), 0u)
      << r.status.message;
}

TEST(GrblDriver, AHardLimitAlarmEndsTheJobWithWhatIsOnTheCanvas) {
  FakeGrbl fake(fake_options(20.0));
  GrblDriver driver(options_for(fake));
  ASSERT_TRUE(driver.connect().ok());
  std::atomic<int> done{0};
  ExecuteCallbacks cb;
  cb.on_stroke_done = [&](const StrokeProgress&) {
    if (++done == 2) fake.raise_alarm(1);
  };
  const ExecutionResult r = driver.execute(test::test_trajectory(6, 1), cb);
  EXPECT_EQ(r.status.code, ErrorCode::protective_stop);
  EXPECT_TRUE(contains(r.status.message, "ALARM:1 (Hard limit")) << r.status.message;
  EXPECT_FALSE(r.motion_unconfirmed);
  EXPECT_GE(r.strokes_done.size(), 2u);
  EXPECT_LT(r.strokes_done.size(), 6u);
  EXPECT_EQ(driver.state().driver_state, DriverState::faulted);
  EXPECT_EQ(fake.state(), "Alarm");
  expect_no_violation(fake);
}

TEST(GrblDriver, AnErrorFromGrblEndsTheJobNamingTheLineAndStopsTheMachine) {
  FakeGrbl fake(fake_options(20.0));
  GrblDriver driver(options_for(fake));
  ASSERT_TRUE(driver.connect().ok());
  fake.refuse_lines_containing("G4P0.25", 22);  // the dwell in the second pot
  std::atomic<int> done{0};
  ExecuteCallbacks cb;
  cb.on_stroke_done = [&](const StrokeProgress&) { ++done; };
  const ExecutionResult r = driver.execute(test::test_trajectory(4, 2), cb);
  EXPECT_EQ(r.status.code, ErrorCode::controller_error);
  EXPECT_TRUE(
      contains(r.status.message, "GRBL refused line 'G4P0.25': error:22 (Undefined feed rate"))
      << r.status.message;
  EXPECT_TRUE(contains(r.status.message, "confirmed Idle")) << r.status.message;
  EXPECT_FALSE(r.motion_unconfirmed);
  EXPECT_EQ(fake.state(), "Idle");
  EXPECT_TRUE(r.strokes_done.empty());  // the first dip's dwell already fails
  expect_no_violation(fake);
}

TEST(GrblDriver, AHoldFromTheMachinesButtonIsReportedAndNeverOverridden) {
  FakeGrbl fake(fake_options(10.0));
  GrblDriver driver(options_for(fake));
  ASSERT_TRUE(driver.connect().ok());
  std::atomic<int> done{0};
  ExecuteCallbacks cb;
  cb.on_stroke_done = [&](const StrokeProgress&) {
    if (++done == 1) fake.press_feed_hold_button(true);
  };
  ExecutionResult r;
  std::thread job([&] { r = driver.execute(test::test_trajectory(3, 1), cb); });
  const auto until = Clock::now() + 5s;
  while (driver.state().driver_state != DriverState::paused && Clock::now() < until)
    std::this_thread::sleep_for(2ms);
  EXPECT_EQ(driver.state().driver_state, DriverState::paused);
  EXPECT_TRUE(contains(driver.state().safety_status, "pins H")) << driver.state().safety_status;
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(fake.state(), "Hold:0");  // the driver did not send '~' by itself
  EXPECT_EQ(done.load(), 1);
  fake.press_feed_hold_button(false);
  fake.press_cycle_start_button();
  job.join();
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_EQ(r.strokes_done, (std::vector<int>{0, 1, 2}));
}

TEST(GrblDriver, ALinkDroppedMidJobLeavesTheMachineInFeedHoldAndSaysSo) {
  FakeGrbl fake(fake_options(10.0));
  GrblDriver driver(options_for(fake));
  ASSERT_TRUE(driver.connect().ok());
  const planning::Trajectory t = test::test_trajectory(6, 2);
  fake.drop_link_after_lines(60, 150ms);
  const ExecutionResult r = driver.execute(t, {});
  EXPECT_EQ(r.status.code, ErrorCode::connection_failed);
  EXPECT_FALSE(r.motion_unconfirmed);
  EXPECT_GE(r.reconnects, 1);
  EXPECT_TRUE(contains(r.status.message, "the link to GRBL was lost after")) << r.status.message;
  EXPECT_TRUE(contains(r.status.message, "put the machine in feed hold: confirmed Hold:0"))
      << r.status.message;
  EXPECT_EQ(fake.state(), "Hold:0");
  EXPECT_LT(r.strokes_done.size(), 6u);
  for (std::size_t i = 0; i < r.strokes_done.size(); ++i)
    EXPECT_EQ(r.strokes_done[i], static_cast<int>(i));
  EXPECT_EQ(driver.state().driver_state, DriverState::faulted);
  expect_no_violation(fake);
  // Connecting again resets the hold (flushing what the lost job left queued).
  ASSERT_TRUE(driver.connect().ok());
  EXPECT_EQ(fake.state(), "Idle");
  std::printf(
      "[figures] GRBL link dropped after 60 lines: %zu strokes acknowledged, %d reconnect\n",
      r.strokes_done.size(), r.reconnects);
}

TEST(GrblDriver, ALinkThatDoesNotComeBackIsAnUnconfirmedStop) {
  FakeGrbl fake(fake_options(10.0));
  GrblDriverOptions o = options_for(fake);
  o.reconnect_attempts = 2;
  GrblDriver driver(o);
  ASSERT_TRUE(driver.connect().ok());
  fake.drop_link_after_lines(40, 60s);
  const ExecutionResult r = driver.execute(test::test_trajectory(6, 2), {});
  EXPECT_EQ(r.status.code, ErrorCode::connection_failed);
  EXPECT_TRUE(r.motion_unconfirmed);
  EXPECT_EQ(r.status.message.rfind("the arm may still be moving: check the machine", 0), 0u)
      << r.status.message;
  EXPECT_TRUE(contains(r.status.message, "could not be re-established")) << r.status.message;
}

TEST(GrblDriver, OptionsAreValidatedInOnePlace) {
  GrblDriverOptions o;
  EXPECT_THROW(GrblDriver{o}, std::invalid_argument);  // neither host nor device
  o.host = "127.0.0.1";
  EXPECT_THROW(GrblDriver{o}, std::invalid_argument);  // no port
  o.port = 23;
  o.baud = 12345;
  EXPECT_THROW(GrblDriver{o}, std::invalid_argument);
  o.baud = 115200;
  o.rx_buffer_bytes = 10;
  EXPECT_THROW(GrblDriver{o}, std::invalid_argument);
  o.rx_buffer_bytes = 128;
  o.device = "/dev/ttyUSB0";
  EXPECT_THROW(GrblDriver{o}, std::invalid_argument);  // both
  o.device.clear();
  EXPECT_NO_THROW(GrblDriver{o});
}

}  // namespace
}  // namespace easel::robot
