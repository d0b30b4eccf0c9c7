#include "easel/robot/motion_profile.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "../test_scenes.hpp"

namespace easel::robot {
namespace {

TEST(Trapezoid, CruisesWhenTheMoveIsLongAndIsATriangleWhenShort) {
  // 100 mm at 50 mm/s, 1000 mm/s²: 0.05 s up, 1.95 s cruising... d/v + v/a.
  EXPECT_NEAR((Trapezoid{100.0, 50.0, 1000.0}.duration_s()), 100.0 / 50.0 + 50.0 / 1000.0, 1e-12);
  // 1 mm never reaches 50 mm/s at 1000 mm/s² (that takes 2.5 mm): 2·sqrt(d/a).
  EXPECT_NEAR((Trapezoid{1.0, 50.0, 1000.0}.duration_s()), 2.0 * std::sqrt(1.0 / 1000.0), 1e-12);
  // The two agree where the triangle just touches the speed.
  EXPECT_NEAR((Trapezoid{2.5, 50.0, 1000.0}.duration_s()), 0.1, 1e-12);
  EXPECT_EQ((Trapezoid{0.0, 50.0, 1000.0}.duration_s()), 0.0);
}

TEST(Trapezoid, PositionIsContinuousMonotoneSymmetricAndEndsAtTheDistance) {
  for (const double distance : {0.3, 2.5, 40.0}) {
    const Trapezoid p{distance, 50.0, 1200.0};
    const double total = p.duration_s();
    double last = 0.0;
    for (int i = 0; i <= 1000; ++i) {
      const double t = total * i / 1000.0;
      const double x = p.position(t);
      EXPECT_GE(x, last - 1e-12);
      EXPECT_LE(x - last, 50.0 * total / 1000.0 + 1e-9);       // never faster than the speed
      EXPECT_NEAR(x + p.position(total - t), distance, 1e-9);  // accelerates as it brakes
      last = x;
    }
    EXPECT_NEAR(p.position(total), distance, 1e-12);
    EXPECT_EQ(p.position(total + 1.0), distance);
    EXPECT_EQ(p.position(-1.0), 0.0);
  }
}

TEST(PlannedMoves, BlendedPolylinesRunAsOneMoveAndTheFirstMoveIsAJointMove) {
  const auto plan = build_execution_plan(test::test_trajectory(2, 1), test::test_studio());
  const auto moves = planned_moves(plan);
  ASSERT_FALSE(moves.empty());
  EXPECT_TRUE(moves.front().joint);
  std::size_t targets = 0;
  for (const auto& m : moves) {
    const auto& w = plan.segments[m.segment].waypoints;
    for (std::size_t k = m.first; k < m.last; ++k)
      EXPECT_GT(w[k].blend_mm, 0.0);  // no stop inside a move
    EXPECT_EQ(w[m.last].blend_mm, 0.0);
    targets += m.last - m.first + 1;
  }
  EXPECT_EQ(targets, plan.waypoint_count());       // every waypoint is reached exactly once
  EXPECT_LT(moves.size(), plan.waypoint_count());  // and the paint polylines are blended
}

TEST(PlannedMoves, TheEstimateAddsTheProfilesAndTheDwells) {
  ExecutionPlan plan;
  plan.joint_speed_rad_s = 1.0;
  plan.joint_acceleration_rad_s2 = 2.0;
  Segment s;
  Waypoint a;
  a.position_mm = {0, 0, 0};
  a.joint_move = true;
  Waypoint b = a;
  b.joint_move = false;
  b.position_mm = {100, 0, 0};
  b.speed_mm_s = 50.0;
  b.acceleration_mm_s2 = 1000.0;
  b.blend_mm = 1.0;
  Waypoint c = b;
  c.position_mm = {100, 100, 0};
  c.blend_mm = 0.0;
  c.dwell_s = 0.25;
  s.waypoints = {a, b, c};
  plan.segments = {s};
  int joint_moves = 0;
  const double estimate = estimate_duration_s(plan, [&](const Waypoint* from, const Waypoint&) {
    EXPECT_EQ(from, nullptr);
    ++joint_moves;
    return 1.5;  // rad
  });
  EXPECT_EQ(joint_moves, 1);
  const double joint = Trapezoid{1.5, 1.0, 2.0}.duration_s();
  const double linear = Trapezoid{200.0, 50.0, 1000.0}.duration_s();  // b blended: one move
  EXPECT_NEAR(estimate, joint + linear + 0.25, 1e-12);
}

}  // namespace
}  // namespace easel::robot
