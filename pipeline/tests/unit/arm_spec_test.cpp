// make_arm's real-arm specs: a GRBL machine is made the way a UR arm is (a studio file required,
// the canvas source checked, the driver connected), through robot::make_driver.

#include <gtest/gtest.h>

#include "easel/pipeline/arm.hpp"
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

}  // namespace
}  // namespace easel::pipeline
