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

}  // namespace
}  // namespace easel::pipeline::stages::detail
