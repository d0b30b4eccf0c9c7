// Every safety mode a UR controller reports is named (as in UR's ur_dashboard_msgs/SafetyStatus)
// and classified; only normal and reduced let the arm move.
#include "../../src/ur_safety.hpp"

#include <gtest/gtest.h>

#include <set>

namespace easel::robot::detail {
namespace {

TEST(UrSafety, EveryESeriesModeIsNamedAndOnlyNormalAndReducedAllowMotion) {
  std::set<std::string> names;
  for (int mode = 1; mode <= 23; ++mode) {
    const SafetyModeInfo info = safety_mode_info(mode);
    if (mode == 21) {  // not assigned by UR
      EXPECT_EQ(info.name, "unknown (21)");
    } else {
      EXPECT_EQ(info.name.find("unknown"), std::string::npos) << mode;
      EXPECT_TRUE(names.insert(info.name).second) << info.name << " twice";
    }
    const bool may_move = mode == 1 || mode == 2;
    EXPECT_EQ(info.code == ErrorCode::successful, may_move) << info.name;
    EXPECT_FALSE(info.meaning.empty());
  }
  EXPECT_EQ(safety_mode_info(3).code, ErrorCode::protective_stop);
  EXPECT_EQ(safety_mode_info(7).code, ErrorCode::emergency_stop);
  EXPECT_EQ(safety_mode_info(15).code, ErrorCode::emergency_stop);  // IMMI emergency stop
  EXPECT_EQ(safety_mode_info(13).name, "system_three_position_enabling_stop");
  EXPECT_EQ(safety_mode_info(22).name, "safety_api_safeguard_stop");
}

TEST(UrSafety, AModeThisDriverDoesNotKnowNeverAllowsMotion) {
  for (const int mode : {0, -1, 24, 99}) {
    const SafetyModeInfo info = safety_mode_info(mode);
    EXPECT_NE(info.code, ErrorCode::successful) << mode;
    EXPECT_EQ(info.name, "unknown (" + std::to_string(mode) + ")");
  }
}

}  // namespace
}  // namespace easel::robot::detail
