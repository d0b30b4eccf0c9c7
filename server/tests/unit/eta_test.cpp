#include "eta.hpp"

#include <gtest/gtest.h>

namespace easel::server {
namespace {

using namespace std::chrono_literals;

TEST(Eta, TheCurrentStageGoesOnAtItsOwnRate) {
  const StageDurations none;
  const SteadyTime t0{};
  StageClock clock{8, "paint", t0, 0.0, std::nullopt};
  EXPECT_FALSE(estimate_eta(clock, none, t0 + 5s).has_value()) << "no progress, no history";
  clock.fraction = 0.25;
  ASSERT_TRUE(estimate_eta(clock, none, t0 + 10s).has_value());
  EXPECT_DOUBLE_EQ(*estimate_eta(clock, none, t0 + 10s), 30.0);
  clock.fraction = 1.0;
  EXPECT_DOUBLE_EQ(*estimate_eta(clock, none, t0 + 10s), 0.0);
  EXPECT_FALSE(estimate_eta(StageClock{}, none, t0).has_value()) << "no stage yet";
}

TEST(Eta, BetweenTwoReportsTheStageCountsDown) {
  const StageDurations none;
  const SteadyTime t0{};
  // A quarter done at 10 s: 30 s left then; 4 s later, with nothing new reported, 26 s.
  const StageClock clock{8, "paint", t0, 0.25, t0 + 10s};
  EXPECT_DOUBLE_EQ(*estimate_eta(clock, none, t0 + 10s), 30.0);
  EXPECT_DOUBLE_EQ(*estimate_eta(clock, none, t0 + 14s), 26.0);
  // Past what it said: nothing left of it, not a growing guess.
  EXPECT_DOUBLE_EQ(*estimate_eta(clock, none, t0 + 50s), 0.0);
}

TEST(Eta, TheStagesStillToComeCountAtTheirMeanDuration) {
  StageDurations history;
  history.record(0, "ingest", 1.0);
  history.record(1, "plan", 2.0);
  history.record(1, "plan", 4.0);
  history.record(2, "paint", 60.0);
  EXPECT_DOUBLE_EQ(*history.mean("plan"), 3.0);
  EXPECT_FALSE(history.mean("segment").has_value());
  EXPECT_DOUBLE_EQ(history.after(0), 63.0);
  EXPECT_DOUBLE_EQ(history.after(2), 0.0);
  const SteadyTime t0{};
  // Half of ingest done after 1 s: 1 s more, then plan and paint.
  EXPECT_DOUBLE_EQ(*estimate_eta({0, "ingest", t0, 0.5, std::nullopt}, history, t0 + 1s), 64.0);
  // Plan has reported nothing yet, 1 s in: its mean says 2 s more.
  EXPECT_DOUBLE_EQ(*estimate_eta({1, "plan", t0, 0.0, std::nullopt}, history, t0 + 1s), 62.0);
  // Longer than ever before: nothing left of it as far as the history knows.
  EXPECT_DOUBLE_EQ(*estimate_eta({1, "plan", t0, 0.0, std::nullopt}, history, t0 + 9s), 60.0);
  history.record(3, "negative", -1.0);
  EXPECT_FALSE(history.mean("negative").has_value()) << "a negative duration is not recorded";
}

}  // namespace
}  // namespace easel::server
