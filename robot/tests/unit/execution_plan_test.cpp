#include "easel/robot/execution_plan.hpp"

#include <gtest/gtest.h>

#include "../test_scenes.hpp"

namespace easel::robot {
namespace {

using planning::MotionKind;

TEST(ExecutionPlan, OneSegmentPerStrokeDipAndWash) {
  const auto plan = build_execution_plan(test::test_trajectory(4, 2), test::test_studio());
  // dip, s0, s1, wash, dip, s2, s3
  ASSERT_EQ(plan.segments.size(), 7u);
  EXPECT_EQ(plan.segments[0].kind, MotionKind::dip);
  EXPECT_EQ(plan.segments[1].stroke, 0);
  EXPECT_EQ(plan.segments[2].stroke, 1);
  EXPECT_EQ(plan.segments[3].kind, MotionKind::wash);
  EXPECT_EQ(plan.segments[4].kind, MotionKind::dip);
  EXPECT_EQ(plan.segments[6].stroke, 3);
  EXPECT_EQ(plan.stroke_count(), 4);
}

TEST(ExecutionPlan, StrokeWaypointsAreTheCanvasPointsInTheBaseFrame) {
  const auto studio = test::test_studio();
  const auto traj = test::test_trajectory(1, 1);
  const auto plan = build_execution_plan(traj, studio);
  const auto& seg = plan.segments[1];
  // travel point, approach end, paint points (first equals approach end: merged), retract top
  std::vector<planning::ToolPoint> expected;
  for (const auto& m : traj.motions) {
    for (const auto& p : m.points) {
      if (expected.empty() || !(expected.back() == p)) expected.push_back(p);
    }
  }
  ASSERT_EQ(seg.waypoints.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const auto& p = expected[i];
    EXPECT_NEAR(
        (seg.waypoints[i].position_mm - studio.canvas.to_base(p.x_mm, p.y_mm, p.z_mm)).norm(), 0.0,
        1e-9);
  }
}

TEST(ExecutionPlan, BlendsOnlyInsidePaintPolylinesAndNeverOverlap) {
  ExecutionPlanOptions options;
  options.blend_mm = 2.0;
  const auto plan = build_execution_plan(test::test_trajectory(2, 1), test::test_studio(), options);
  for (const auto& seg : plan.segments) {
    const auto& w = seg.waypoints;
    ASSERT_FALSE(w.empty());
    EXPECT_EQ(w.front().blend_mm, 0.0);
    EXPECT_EQ(w.back().blend_mm, 0.0);
    for (std::size_t i = 1; i + 1 < w.size(); ++i) {
      if (w[i].kind != MotionKind::paint) {
        EXPECT_EQ(w[i].blend_mm, 0.0);
      }
      const double shorter = std::min((w[i].position_mm - w[i - 1].position_mm).norm(),
                                      (w[i + 1].position_mm - w[i].position_mm).norm());
      EXPECT_LE(w[i].blend_mm, options.blend_fraction * shorter + 1e-12);
    }
  }
  const auto& stroke = plan.segments[1].waypoints;
  int blended = 0;
  for (const auto& w : stroke)
    blended += w.blend_mm > 0.0 ? 1 : 0;
  EXPECT_GT(blended, 0);
}

TEST(ExecutionPlan, RejectsDipWithoutPotAndBadSpeeds) {
  auto studio = test::test_studio();
  studio.paint_pots_mm.resize(1);
  try {
    (void)build_execution_plan(test::test_trajectory(4, 2), studio);
    FAIL() << "dip of colour 1 accepted with one pot";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("colour 1"), std::string::npos);
  }
  auto traj = test::test_trajectory(1, 1);
  traj.motions[2].speed_mm_s = 0.0;
  try {
    (void)build_execution_plan(traj, test::test_studio());
    FAIL() << "zero speed accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("motion 2"), std::string::npos);
  }
}

TEST(ExecutionPlan, RejectsAStrokeThatResumesAfterAnother) {
  auto traj = test::test_trajectory(2, 1);
  // Append another paint motion of stroke 0 after stroke 1 has run.
  traj.motions.push_back(
      planning::Motion{MotionKind::paint, {{10, 10, -0.5}, {20, 10, -0.5}}, 50.0, 0, 0});
  EXPECT_THROW((void)build_execution_plan(traj, test::test_studio()), std::invalid_argument);
}

TEST(ExecutionPlan, LimitsTheNumberOfSegments) {
  ExecutionPlanOptions options;
  options.max_segments = 3;
  EXPECT_THROW(
      (void)build_execution_plan(test::test_trajectory(5, 1), test::test_studio(), options),
      std::invalid_argument);
}

}  // namespace
}  // namespace easel::robot
