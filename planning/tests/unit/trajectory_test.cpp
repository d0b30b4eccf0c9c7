#include "easel/planning/trajectory.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace easel::planning {
namespace {

Trajectory two_strokes() {
  Trajectory t;
  t.canvas_width_mm = 300;
  t.canvas_height_mm = 200;
  t.brush_radius_mm = 3;
  t.motions.push_back({MotionKind::dip, {}, 40, -1, 2});
  t.motions.push_back({MotionKind::paint, {{1, 2, -0.5}, {10, 2, -0.5}}, 30, 0, 2});
  t.motions.push_back({MotionKind::retract, {{10, 2, 5}}, 60, 0, 2});
  t.motions.push_back({MotionKind::paint, {{20, 20, -0.5}, {20, 40, -0.5}}, 30, 1, 2});
  return t;
}

TEST(Trajectory, JsonRoundTripIsExact) {
  const Trajectory t = two_strokes();
  const auto back = nlohmann::json(t).get<Trajectory>();
  EXPECT_EQ(back, t);
  EXPECT_EQ(back.stroke_count(), 2);
}

TEST(Trajectory, RejectsUnknownFieldsNamingThem) {
  nlohmann::json j = two_strokes();
  j["motions"][1]["colr"] = 1;
  try {
    (void)j.get<Trajectory>();
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("motions[1]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("colr"), std::string::npos) << e.what();
  }
}

TEST(Trajectory, RejectsBadValues) {
  nlohmann::json j = two_strokes();
  j["motions"][0]["kind"] = "fly";
  EXPECT_THROW((void)j.get<Trajectory>(), std::invalid_argument);
  j = two_strokes();
  j["canvas_width_mm"] = -1;
  EXPECT_THROW((void)j.get<Trajectory>(), std::invalid_argument);
  j = two_strokes();
  j["motions"][1]["points"][0] = {1, 2};
  EXPECT_THROW((void)j.get<Trajectory>(), std::invalid_argument);
}

// Found by fuzz/trajectory_fuzz.cpp: a missing "motions" escaped as nlohmann's out_of_range, and
// an integer field given as 1e300 was cast to int (undefined behaviour).
TEST(Trajectory, RefusesMissingMotionsAndNonIntegerIndicesAsInvalidArgument) {
  nlohmann::json j = two_strokes();
  j.erase("motions");
  EXPECT_THROW((void)j.get<Trajectory>(), std::invalid_argument);
  for (const nlohmann::json& bad :
       {nlohmann::json(1e300), nlohmann::json(1.5), nlohmann::json(1LL << 40), nlohmann::json("1"),
        nlohmann::json(-10)}) {
    j = two_strokes();
    j["motions"][1]["stroke"] = bad;
    EXPECT_THROW((void)j.get<Trajectory>(), std::invalid_argument) << bad.dump();
  }
}

}  // namespace
}  // namespace easel::planning
