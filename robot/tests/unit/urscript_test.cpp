#include "easel/robot/urscript.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <numbers>

#include "../test_scenes.hpp"
#include "easel/robot/testing/fake_ur_controller.hpp"

namespace easel::robot {
namespace {

UrProgram program_for(const StudioLayout& studio, int tag = 9) {
  UrProgram p;
  p.tag = tag;
  p.tip = studio.brush;
  p.host = "192.168.0.5";
  p.port = 50002;
  return p;
}

Eigen::Vector3d position_mm(const MotionMessage& m) {
  return Eigen::Vector3d(m[1], m[2], m[3]) / 1000.0;
}

int line_count(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

TEST(UrScript, ProgressValuesCarryTagAndCount) {
  EXPECT_EQ(decode_progress(encode_progress(7, 123)).tag, 7);
  EXPECT_EQ(decode_progress(encode_progress(7, 123)).segments_done, 123);
  EXPECT_EQ(decode_progress(encode_progress(kMaxProgramTag, 65535)).tag, kMaxProgramTag);
  EXPECT_THROW((void)encode_progress(0, 1), std::invalid_argument);
  EXPECT_THROW((void)encode_progress(1, 65536), std::invalid_argument);
  EXPECT_EQ(decode_progress(-5).tag, 0);
}

TEST(UrScript, PoseIsMetresAndRotationVector) {
  const Eigen::Matrix3d down = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const auto p = to_ur_pose({400.0, -50.0, 120.0}, down);
  EXPECT_DOUBLE_EQ(p[0], 0.4);
  EXPECT_DOUBLE_EQ(p[1], -0.05);
  EXPECT_DOUBLE_EQ(p[2], 0.12);
  EXPECT_NEAR(Eigen::Vector3d(p[3], p[4], p[5]).norm(), std::numbers::pi, 1e-9);
  EXPECT_NEAR(std::abs(p[3]), std::numbers::pi, 1e-9);
}

// The program is the shipped file with this job's values in place: no placeholder left, every
// value where the controller expects it, and the fake controller's URScript compiler takes it.
TEST(UrScript, ControlProgramIsTheShippedScriptWithTheJobsValues) {
  const auto studio = test::test_studio();
  UrScriptOptions options;
  options.keepalive_register = 30;
  options.watchdog_hz = 5.0;
  const std::string script = control_program(program_for(studio), options);
  EXPECT_EQ(script.find("{{"), std::string::npos);
  EXPECT_NE(script.find("rtde_set_watchdog(\"input_int_register_30\", 5.000000, \"stop\")"),
            std::string::npos);
  EXPECT_NE(script.find("socket_open(\"192.168.0.5\", 50002, \"easel_motion\")"),
            std::string::npos);
  EXPECT_NE(script.find("set_tcp(p[0.000000,0.000000,0.180000,0,0,0])"), std::string::npos);
  EXPECT_NE(script.find("write_output_integer_register(24, " +
                        std::to_string(encode_progress(9, 0)) + ")"),
            std::string::npos);
  EXPECT_LE(line_count(script), kMaxScriptLines);
  const auto compiled = testing::compile_urscript(script);
  const auto& calls = compiled.calls;
  for (const char* f : {"set_tcp", "rtde_set_watchdog", "socket_open", "socket_read_binary_integer",
                        "movel", "movej", "stopj"}) {
    EXPECT_NE(std::find(calls.begin(), calls.end(), f), calls.end()) << f;
  }
  // The watchdog is armed before the program can move.
  EXPECT_LT(std::find(calls.begin(), calls.end(), "rtde_set_watchdog") - calls.begin(),
            std::find(calls.begin(), calls.end(), "movel") - calls.begin());
}

TEST(UrScript, ControlProgramRefusesValuesTheControllerWouldNotTake) {
  const auto studio = test::test_studio();
  auto bad_host = program_for(studio);
  bad_host.host = "pc\", 1)\n  halt\n#";
  EXPECT_THROW((void)control_program(bad_host), std::invalid_argument);
  UrScriptOptions fieldbus;
  fieldbus.progress_register = 3;  // 0–23 belong to fieldbus and PLC
  EXPECT_THROW((void)control_program(program_for(studio), fieldbus), std::invalid_argument);
  UrScriptOptions no_watchdog;
  no_watchdog.watchdog_hz = 0.0;
  EXPECT_THROW((void)control_program(program_for(studio), no_watchdog), std::invalid_argument);
  auto no_port = program_for(studio);
  no_port.port = 0;
  EXPECT_THROW((void)control_program(no_port), std::invalid_argument);
}

TEST(UrScript, MessagesReproduceThePlanAndReportEverySegment) {
  const auto studio = test::test_studio();
  const auto plan = build_execution_plan(test::test_trajectory(3, 2), studio);
  const auto messages = motion_messages(plan, program_for(studio));
  ASSERT_EQ(messages.size(), plan.waypoint_count() + 1);
  EXPECT_EQ(messages.back(), MotionMessage{});  // the end message
  EXPECT_EQ(messages.front()[0], static_cast<std::int32_t>(MotionCommand::joint));
  std::size_t i = 0;
  for (std::size_t k = 0; k < plan.segments.size(); ++k) {
    for (std::size_t j = 0; j < plan.segments[k].waypoints.size(); ++j, ++i) {
      const Waypoint& w = plan.segments[k].waypoints[j];
      const MotionMessage& m = messages[i];
      EXPECT_LT((position_mm(m) - w.position_mm).norm(), 1e-3);
      if (m[0] == static_cast<std::int32_t>(MotionCommand::linear)) {
        EXPECT_NEAR(m[7] / 1e6, w.speed_mm_s / 1000.0, 1e-6);
        EXPECT_NEAR(m[8] / 1e6, w.acceleration_mm_s2 / 1000.0, 1e-6);
        EXPECT_NEAR(m[9] / 1e6, w.blend_mm / 1000.0, 1e-6);
      }
      EXPECT_NEAR(m[10] / 1e6, w.dwell_s, 1e-6);
      const bool last = j + 1 == plan.segments[k].waypoints.size();
      if (last) {
        EXPECT_EQ(decode_progress(m[11]).tag, 9);
        EXPECT_EQ(decode_progress(m[11]).segments_done, static_cast<int>(k + 1));
        // A blended move would let the progress write run before the segment ends.
        EXPECT_EQ(m[9], 0);
      } else {
        EXPECT_EQ(m[11], 0);
      }
    }
  }
}

TEST(UrScript, ResumedStreamLiftsFirstAndStartsAtTheGivenSegment) {
  const auto studio = test::test_studio();
  const auto plan = build_execution_plan(test::test_trajectory(3, 1), studio);
  auto program = program_for(studio, 4);
  program.first_segment = 2;
  program.resume = true;
  const auto messages = motion_messages(plan, program);
  ASSERT_GE(messages.size(), 3u);
  EXPECT_EQ(messages[0][0], static_cast<std::int32_t>(MotionCommand::tool_lift));
  EXPECT_LT(messages[0][3], 0);  // backs off along −tool z: away from the canvas
  EXPECT_EQ(messages[1][0], static_cast<std::int32_t>(MotionCommand::joint));
  EXPECT_LT((position_mm(messages[1]) - plan.segments[2].waypoints.front().position_mm).norm(),
            1e-3);
  EXPECT_NE(control_program(program).find(std::to_string(encode_progress(4, 2))),
            std::string::npos);
  program.first_segment = 99;
  EXPECT_THROW((void)motion_messages(plan, program), std::invalid_argument);
}

TEST(UrScript, JointMovesAndDwellsComeFromThePlan) {
  auto studio = test::test_studio();
  studio.dwell_s = 0.4;
  studio.joint_speed_rad_s = 0.7;
  const auto plan = build_execution_plan(test::test_trajectory(2, 1), studio);
  int dwells = 0;
  for (const auto& m : motion_messages(plan, program_for(studio))) {
    if (m[0] == static_cast<std::int32_t>(MotionCommand::joint)) {
      EXPECT_EQ(m[7], 700000);
    }
    if (m[10] == 0) continue;
    ++dwells;
    EXPECT_EQ(m[10], 400000);
    EXPECT_EQ(m[9], 0);  // a dwell is an exact stop
  }
  EXPECT_EQ(dwells, 1);  // the one dip of a one-colour job
}

TEST(UrScript, WireIsBigEndianInt32) {
  MotionMessage m{};
  m[0] = 1;
  m[1] = -2;
  m[11] = 0x01020304;
  const auto bytes = to_wire(m);
  EXPECT_EQ(bytes[3], 1);
  EXPECT_EQ(bytes[4], 0xff);
  EXPECT_EQ(bytes[7], 0xfe);
  EXPECT_EQ(bytes[44], 1);
  EXPECT_EQ(bytes[47], 4);
}

}  // namespace
}  // namespace easel::robot
