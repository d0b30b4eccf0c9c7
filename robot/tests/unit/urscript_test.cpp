#include "easel/robot/urscript.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numbers>

#include "../test_scenes.hpp"
#include "easel/robot/testing/fake_ur_controller.hpp"

namespace easel::robot {
namespace {

using testing::ScriptInstruction;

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

TEST(UrScript, ProgramReproducesThePlanAndReportsEverySegment) {
  const auto studio = test::test_studio();
  const auto plan = build_execution_plan(test::test_trajectory(3, 2), studio);
  UrProgram program;
  program.tag = 9;
  program.tip = studio.brush;
  const std::string script = generate_urscript(plan, program);
  const auto ins = testing::parse_urscript(script);
  ASSERT_FALSE(ins.empty());
  EXPECT_EQ(ins[0].kind, ScriptInstruction::Kind::set_tcp);
  EXPECT_NEAR(ins[0].pose[2], 0.180, 1e-9);
  std::vector<Eigen::Vector3d> targets;
  std::vector<std::int32_t> progress;
  for (const auto& i : ins) {
    if (i.kind == ScriptInstruction::Kind::movel || i.kind == ScriptInstruction::Kind::movej) {
      targets.emplace_back(i.pose[0] * 1000, i.pose[1] * 1000, i.pose[2] * 1000);
    }
    if (i.kind == ScriptInstruction::Kind::write_register) progress.push_back(i.register_value);
  }
  std::vector<Eigen::Vector3d> expected;
  for (const auto& s : plan.segments) {
    for (const auto& w : s.waypoints)
      expected.push_back(w.position_mm);
  }
  ASSERT_EQ(targets.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i)
    EXPECT_LT((targets[i] - expected[i]).norm(), 1e-3);
  ASSERT_EQ(progress.size(), plan.segments.size() + 1);
  for (std::size_t k = 0; k < progress.size(); ++k) {
    EXPECT_EQ(decode_progress(progress[k]).tag, 9);
    EXPECT_EQ(decode_progress(progress[k]).segments_done, static_cast<int>(k));
  }
}

TEST(UrScript, ResumedProgramLiftsFirstAndStartsAtTheGivenSegment) {
  const auto plan = build_execution_plan(test::test_trajectory(3, 1), test::test_studio());
  UrProgram program;
  program.first_segment = 2;
  program.tag = 4;
  program.resume = true;
  const auto ins = testing::parse_urscript(generate_urscript(plan, program));
  ASSERT_GE(ins.size(), 5u);
  EXPECT_EQ(ins[1].kind, ScriptInstruction::Kind::watchdog);  // before anything moves
  EXPECT_EQ(ins[2].kind, ScriptInstruction::Kind::write_register);
  EXPECT_EQ(decode_progress(ins[2].register_value).segments_done, 2);
  EXPECT_EQ(ins[3].kind, ScriptInstruction::Kind::lift);
  EXPECT_LT(ins[3].pose[2], 0.0);  // backs off along −tool z: away from the canvas
  EXPECT_EQ(ins[4].kind,
            ScriptInstruction::Kind::movej);  // reaches the segment start in free space
  const auto& first = plan.segments[2].waypoints.front().position_mm;
  EXPECT_LT((Eigen::Vector3d(ins[4].pose[0], ins[4].pose[1], ins[4].pose[2]) * 1000 - first).norm(),
            1e-3);
  EXPECT_THROW((void)generate_urscript(plan, UrProgram{99, 1, false, {}}), std::invalid_argument);
}

TEST(UrScript, TheProgramGuardsItselfWithAWatchdogOnTheKeepAlive) {
  const auto plan = build_execution_plan(test::test_trajectory(2, 1), test::test_studio());
  UrScriptOptions options;
  options.keepalive_register = 30;
  options.watchdog_hz = 5.0;
  const auto ins = testing::parse_urscript(generate_urscript(plan, UrProgram{}, options));
  ASSERT_GE(ins.size(), 3u);
  EXPECT_EQ(ins[1].kind, ScriptInstruction::Kind::watchdog);
  EXPECT_EQ(ins[1].watchdog_input, "input_int_register_30");
  EXPECT_DOUBLE_EQ(ins[1].watchdog_hz, 5.0);
  EXPECT_TRUE(ins[1].watchdog_stops);
  options.watchdog_hz = 0.0;
  for (const auto& i : testing::parse_urscript(generate_urscript(plan, UrProgram{}, options)))
    EXPECT_NE(i.kind, ScriptInstruction::Kind::watchdog);
}

TEST(UrScript, DwellsBecomeSleepsAndSpeedsComeFromThePlan) {
  auto studio = test::test_studio();
  studio.dwell_s = 0.4;
  studio.joint_speed_rad_s = 0.7;
  const auto plan = build_execution_plan(test::test_trajectory(2, 1), studio);
  const std::string script = generate_urscript(plan, UrProgram{});
  const auto ins = testing::parse_urscript(script);
  int sleeps = 0;
  for (std::size_t i = 0; i < ins.size(); ++i) {
    if (ins[i].kind == ScriptInstruction::Kind::movej) {
      EXPECT_NEAR(ins[i].speed, 0.7, 1e-9);
    }
    if (ins[i].kind != ScriptInstruction::Kind::sleep) continue;
    ++sleeps;
    EXPECT_NEAR(ins[i].sleep_s, 0.4, 1e-9);
    ASSERT_GT(i, 0u);
    EXPECT_EQ(ins[i - 1].blend_m, 0.0);  // a dwell is an exact stop
  }
  EXPECT_EQ(sleeps, 1);                                     // the one dip of a one-colour job
  EXPECT_NE(script.find("a=1.200000"), std::string::npos);  // StudioMoves' tool acceleration
  EXPECT_NE(script.find("write_output_integer_register(24,"), std::string::npos);
}

TEST(UrScript, BlendRadiiAreZeroBeforeEveryProgressWrite) {
  const auto plan = build_execution_plan(test::test_trajectory(2, 1), test::test_studio());
  const auto ins = testing::parse_urscript(generate_urscript(plan, UrProgram{}));
  for (std::size_t i = 1; i < ins.size(); ++i) {
    if (ins[i].kind == ScriptInstruction::Kind::write_register &&
        ins[i - 1].kind == ScriptInstruction::Kind::movel) {
      EXPECT_EQ(ins[i - 1].blend_m,
                0.0);  // a blended move would let the write run before the stroke ends
    }
  }
}

TEST(FakeScriptParser, RejectsWhatItDoesNotUnderstand) {
  EXPECT_THROW((void)testing::parse_urscript("movel(p[0,0,0,0,0,0], v=0.1)\n"),
               std::invalid_argument);
  EXPECT_THROW((void)testing::parse_urscript("def f():\n  popup(\"hi\")\nend\n"),
               std::invalid_argument);
  EXPECT_THROW((void)testing::parse_urscript("def f():\n  movel(p[0,0,0,0,0], v=0.1)\nend\n"),
               std::invalid_argument);
  EXPECT_THROW((void)testing::parse_urscript("def f():\n  movel(p[0,0,0,0,0,0], a=1)\nend\n"),
               std::invalid_argument);
  EXPECT_THROW((void)testing::parse_urscript("def f():\n"), std::invalid_argument);
}

}  // namespace
}  // namespace easel::robot
