// make_arm's specs: a GRBL machine is made the way a UR arm is (a studio file required, the
// canvas source checked, the driver connected), through robot::make_driver; a simulated arm's
// options (playback_rate) are read and checked before the studio is built.

#include <gtest/gtest.h>

#include "arm_canvas.hpp"
#include "easel/pipeline/arm.hpp"
#include "easel/robot/studio.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::pipeline {
namespace {

std::string refusal(const std::string& spec) {
  try {
    (void)make_arm(spec);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "accepted";
}

TEST(ArmSpec, AGrblMachineNeedsItsStudioFileAsAUrArmDoes) {
  for (const std::string spec :
       {"grbl+tcp://127.0.0.1:1", "grbl:///dev/ttyUSB0", "ur://127.0.0.1"}) {
    EXPECT_NE(refusal(spec).find("a real arm needs its studio file"), std::string::npos) << spec;
  }
}

TEST(ArmSpec, AGrblMachineTakesThePostedCanvasOrNone) {
  const std::string studio =
      (easel::testing::source_dir() / "assets/grbl/plotter-studio.json").string();
  EXPECT_NE(refusal("grbl+tcp://127.0.0.1:1?studio=" + studio + "&canvas=rendered")
                .find("canvas=posted or canvas=none"),
            std::string::npos);
  // The spec is whole; nothing listens on port 1, and the driver says so.
  const std::string why = refusal("grbl+tcp://127.0.0.1:1?studio=" + studio + "&canvas=none");
  EXPECT_NE(why.find("connection_failed"), std::string::npos) << why;
  EXPECT_NE(why.find("GRBL at 127.0.0.1:1"), std::string::npos) << why;
}

TEST(ArmSpec, ASimulatedArmTakesAPlaybackRate) {
  EXPECT_EQ(detail::parse_sim_spec("sim").options.studio.playback_rate, 0.0);
  const detail::SimSpec paced = detail::parse_sim_spec("sim:scene.json?playback_rate=2.5");
  EXPECT_EQ(paced.scene, std::filesystem::path("scene.json"));
  EXPECT_EQ(paced.options.studio.playback_rate, 2.5);
  EXPECT_EQ(detail::parse_sim_spec("sim?playback_rate=1").options.studio.playback_rate, 1.0);
  // With the canvas option beside it, as a user writes it.
  const auto arm = make_arm("sim?canvas=posted&playback_rate=50");
  ASSERT_NE(arm, nullptr);
  EXPECT_EQ(arm->canvas_source(), CanvasSource::posted);
}

TEST(ArmSpec, ASimulatedArmRefusesAnUnknownOptionOrABadRateNamingIt) {
  for (const std::string rate : {"-1", "fast", "", "1x", "inf", "nan"}) {
    const std::string why = refusal("sim?playback_rate=" + rate);
    EXPECT_NE(why.find("playback_rate='" + rate + "' must be a number >= 0"), std::string::npos)
        << why;
    EXPECT_EQ(why.rfind("arm 'sim?playback_rate=", 0), 0U) << why;
  }
  EXPECT_NE(refusal("sim?speed=2").find("'speed' is not an option of a simulated arm"),
            std::string::npos);
  EXPECT_NE(refusal("sim:?playback_rate=1").find("the scene file is missing"), std::string::npos);
}

// sim?robot=gantry: the bundled gantry, moving as the plotter studio file says (the file a real
// GRBL gantry paints with), not with the 6-axis arm's defaults.
TEST(ArmSpec, ASimulatedGantryIsTheBundledOneInThePlotterStudio) {
  const detail::SimSpec gantry = detail::parse_sim_spec("sim?robot=gantry&playback_rate=2");
  EXPECT_EQ(gantry.scene.filename(), "scene.json");
  EXPECT_EQ(gantry.scene.parent_path().filename(), "gantry");
  EXPECT_EQ(gantry.options.studio.playback_rate, 2.0);
  const auto& moves = gantry.options.studio.moves;
  EXPECT_EQ(moves.container_clearance_mm, 30.0);
  EXPECT_EQ(moves.container_speed_mm_s, 100.0);
  EXPECT_EQ(moves.joint_speed_rad_s, 0.15) << "the gantry's rapids, m/s";
  const detail::SimSpec arm = detail::parse_sim_spec("sim?robot=arm");
  EXPECT_EQ(arm.scene, detail::parse_sim_spec("sim").scene);
  EXPECT_EQ(arm.options.studio.moves.container_clearance_mm,
            robot::StudioMoves{}.container_clearance_mm);

  const auto made = make_arm("sim?robot=gantry");
  ASSERT_NE(made, nullptr);
  EXPECT_EQ(made->driver().capabilities().degrees_of_freedom, 3);
  EXPECT_EQ(made->spec(), "sim?robot=gantry");

  EXPECT_NE(refusal("sim?robot=scara").find("robot='scara' is not a bundled simulated machine"),
            std::string::npos);
  EXPECT_NE(refusal("sim:scene.json?robot=gantry")
                .find("a scene file (sim:<scene.json>) names "
                      "its own robot"),
            std::string::npos);
}

}  // namespace
}  // namespace easel::pipeline
