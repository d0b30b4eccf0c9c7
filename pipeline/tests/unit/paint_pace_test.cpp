#include "stages/paint_pace.hpp"

#include <gtest/gtest.h>

namespace easel::pipeline::stages::detail {
namespace {

using namespace std::chrono_literals;
using Clock = PaintPace::Clock;

// Round 0: 10 strokes of 1 s and 2 trips to the pots of 3 s (16 s); a 2 s pause; then a repair
// round whose strokes take 0.5 s.
TEST(PaintPace, StrokesTripsAndPausesAreTimedApart) {
  const Clock::time_point t0{};
  PaintPace pace(t0);
  pace.round_started(t0, false);
  Clock::time_point t = t0;
  for (int trip = 0; trip < 2; ++trip) {
    pace.arm_state(t, true);
    t += 3s;
    pace.arm_state(t, false);
    for (int s = 0; s < 5; ++s)
      t += 1s;
    pace.progress(5 * (trip + 1), trip + 1);
  }
  // What is left of round 0 (nothing) and 3 repair rounds of 4 strokes and a trip each, at round
  // 0's pace: 3 × (4 × 1 s + 3 s), no pause known yet.
  PaintPace::Left left{0, 0, 3, 4, 1};
  EXPECT_DOUBLE_EQ(pace.seconds_left(left, t), 21.0);
  pace.round_finished(t);
  EXPECT_DOUBLE_EQ(pace.elapsed(t), 16.0);
  EXPECT_FALSE(pace.gap().has_value());

  t += 2s;
  pace.round_started(t, true);
  EXPECT_DOUBLE_EQ(*pace.gap(), 2.0);
  for (int s = 0; s < 20; ++s) {
    t += 500ms;
    pace.progress(10 + s + 1, 2);
  }
  // 20 repair strokes at 0.5 s: this round's pace now sets the rounds to come. Left: 4 strokes
  // of this round, then 2 rounds of 4 strokes, a trip (3 s) and a pause (2 s) each.
  left = {4, 0, 2, 4, 1};
  EXPECT_DOUBLE_EQ(pace.seconds_left(left, t), 4 * 0.5 + 2 * (4 * 0.5 + 3.0 + 2.0));
}

// An arm that tells its plan and its clock: a repair round planned at 100 s of the arm's clock
// for 20 strokes, the clock running 25 times faster than the wall (a paced simulator).
TEST(PaintPace, ARoundsPlanOnTheArmsClockSetsWhatIsLeft) {
  const Clock::time_point t0{};
  PaintPace pace(t0);
  pace.round_started(t0, false);
  pace.round_finished(t0 + 10s);
  const Clock::time_point t1 = t0 + 10s + 500ms;  // a 0.5 s pause between the rounds
  pace.round_started(t1, true);
  pace.round_planned(100.0);
  pace.arm_state(t1, false, 40.0);
  // No rate yet (the clock has not moved): what was measured decides.
  PaintPace::Left left{20, 0, 2, 10, 0, 20};
  const double measured = pace.seconds_left(left, t1);
  pace.arm_state(t1 + 1s, false, 65.0);
  // 75 s of the plan left at 0.04 s a second: 3 s; then 2 rounds of 10 strokes at this round's
  // 5 s (0.2 s of wall) a stroke and a pause each.
  left.strokes_in_round = 15;
  EXPECT_DOUBLE_EQ(pace.seconds_left(left, t1 + 1s), 3.0 + 2 * (10 * 0.2 + 0.5));
  EXPECT_NE(measured, pace.seconds_left(left, t1 + 1s));
  // Half a second later with no new sample of the clock, half a second less.
  EXPECT_DOUBLE_EQ(pace.seconds_left(left, t1 + 1500ms), 2.5 + 2 * (10 * 0.2 + 0.5));
  // Past the plan's end the round has nothing left, whatever the strokes say.
  pace.arm_state(t1 + 5s, false, 150.0);
  left.rounds = 0;
  EXPECT_DOUBLE_EQ(pace.seconds_left(left, t1 + 5s), 0.0);
}

// A plan the arm reports in round 0 sets the round's rest; the repair rounds to come stay
// measured (round 0's long strokes say little of a repair round's dabs).
TEST(PaintPace, InRoundZeroTheRoundsToComeStayMeasured) {
  const Clock::time_point t0{};
  PaintPace pace(t0);
  pace.round_started(t0, false);
  pace.round_planned(20.0);
  pace.arm_state(t0, false, 0.0);
  for (int s = 0; s < 5; ++s)
    pace.progress(s + 1, 0);
  pace.arm_state(t0 + 5s, false, 5.0);  // a real arm: its clock runs with the wall
  const PaintPace::Left left{5, 0, 1, 4, 0, 10};
  // 15 s of the plan left; a round of 4 strokes at round 0's measured 1 s a stroke.
  EXPECT_DOUBLE_EQ(pace.seconds_left(left, t0 + 5s), 15.0 + 4 * 1.0);
}

}  // namespace
}  // namespace easel::pipeline::stages::detail
