#include "easel/robot/execution_plan.hpp"

#include <gtest/gtest.h>

#include <cmath>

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
  // From the pot: a joint move to the transit height above the travel point, then the travel
  // point, approach end, paint points (first equals approach end: merged), retract top.
  ASSERT_FALSE(seg.waypoints.empty());
  EXPECT_TRUE(seg.waypoints.front().joint_move);
  const auto& first = traj.motions[1].points.front();
  EXPECT_NEAR(
      (seg.waypoints.front().position_mm -
       studio.canvas.to_base(first.x_mm, first.y_mm, first.z_mm + studio.canvas_clearance_mm))
          .norm(),
      0.0, 1e-9);
  std::vector<planning::ToolPoint> expected;
  for (const auto& m : traj.motions) {
    for (const auto& p : m.points) {
      if (expected.empty() || !(expected.back() == p)) expected.push_back(p);
    }
  }
  ASSERT_EQ(seg.waypoints.size(), expected.size() + 1);
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const auto& p = expected[i];
    EXPECT_NEAR(
        (seg.waypoints[i + 1].position_mm - studio.canvas.to_base(p.x_mm, p.y_mm, p.z_mm)).norm(),
        0.0, 1e-9);
    EXPECT_FALSE(seg.waypoints[i + 1].joint_move);
  }
}

TEST(ExecutionPlan, TransfersLiftOffTheCanvasBeforeAFreeSpaceMove) {
  const auto studio = test::test_studio();
  const auto plan = build_execution_plan(test::test_trajectory(4, 2), studio);
  // dip, s0, s1, wash, dip, s2, s3: the wash starts by backing off the canvas along its normal.
  const auto& before = plan.segments[2].waypoints.back();
  const auto& wash = plan.segments[3].waypoints;
  ASSERT_GE(wash.size(), 2u);
  EXPECT_FALSE(wash[0].joint_move);
  const Eigen::Vector3d lifted =
      before.position_mm - studio.canvas_clearance_mm * studio.canvas.axes.col(2);
  EXPECT_NEAR((wash[0].position_mm - lifted).norm(), 0.0, 1e-9);
  const Eigen::Vector3d on_canvas = studio.canvas.to_canvas(wash[0].position_mm);
  EXPECT_NEAR(on_canvas.z() - studio.canvas.to_canvas(before.position_mm).z(),
              studio.canvas_clearance_mm, 1e-9);
  EXPECT_TRUE(wash[1].joint_move);  // then free space to above the cup
  // The next dip needs no lift: the brush is already above a container.
  EXPECT_TRUE(plan.segments[4].waypoints.front().joint_move);
}

TEST(ExecutionPlan, DipsAndRinsesDwellAtTheBottomAndSayWhatHappensToTheBrush) {
  auto studio = test::test_studio();
  studio.wash_repeats = 3;
  const auto plan = build_execution_plan(test::test_trajectory(4, 2), studio);
  auto bottoms = [](const Segment& s, BrushEvent e) {
    int n = 0;
    for (const auto& w : s.waypoints) {
      if (w.event != e) continue;
      ++n;
      EXPECT_EQ(w.dwell_s, StudioMoves{}.dwell_s);
      EXPECT_EQ(w.blend_mm, 0.0);
    }
    return n;
  };
  EXPECT_EQ(plan.segments[0].colour, 0);
  EXPECT_EQ(bottoms(plan.segments[0], BrushEvent::load), 1);
  EXPECT_EQ(bottoms(plan.segments[3], BrushEvent::rinse), 3);
  EXPECT_EQ(plan.segments[4].colour, 1);
  const Eigen::Vector3d rim = studio.paint_pots_mm[1];
  for (const auto& w : plan.segments[4].waypoints) {
    if (w.event == BrushEvent::load) {
      EXPECT_NEAR((w.position_mm - rim).norm(), studio.dip_depth_mm, 1e-9);
    }
  }
}

TEST(ExecutionPlan, ADabWithoutLengthHoldsTheBrushDown) {
  auto traj = test::test_trajectory(1, 1);
  for (auto& m : traj.motions) {
    if (m.kind == MotionKind::paint) m.points.resize(1);
  }
  const auto plan = build_execution_plan(traj, test::test_studio());
  int held = 0;
  for (const auto& w : plan.segments[1].waypoints) {
    if (w.kind == MotionKind::paint && w.dwell_s > 0.0) {
      ++held;
      EXPECT_EQ(w.dwell_s, StudioMoves{}.dab_dwell_s);
    }
  }
  EXPECT_EQ(held, 1);
}

TEST(ExecutionPlan, EveryWaypointNamesItsTrajectoryMotion) {
  const auto traj = test::test_trajectory(3, 2);
  const auto plan = build_execution_plan(traj, test::test_studio());
  int previous = 0;
  for (const auto& s : plan.segments) {
    for (const auto& w : s.waypoints) {
      ASSERT_GE(w.motion, 0);
      ASSERT_LT(w.motion, static_cast<int>(traj.motions.size()));
      EXPECT_GE(w.motion, previous);  // in trajectory order
      previous = w.motion;
      const int stroke = traj.motions[static_cast<std::size_t>(w.motion)].stroke;
      if (s.stroke >= 0) {
        EXPECT_TRUE(stroke < 0 || stroke == s.stroke);  // never another stroke's motion
      }
    }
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
  studio.paint_pots_mm[1] = Eigen::Vector3d::Constant(std::nan(""));
  try {
    (void)build_execution_plan(test::test_trajectory(4, 2), studio);
    FAIL() << "dip of colour 1 accepted with its pot unknown";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("colour 1"), std::string::npos);
  }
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
