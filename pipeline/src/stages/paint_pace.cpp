#include "stages/paint_pace.hpp"

#include <algorithm>

namespace easel::pipeline::stages::detail {
namespace {

double seconds(PaintPace::Clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

}  // namespace

PaintPace::PaintPace(Clock::time_point start) : start_(start) {}

void PaintPace::round_started(Clock::time_point now, bool repair) {
  const std::lock_guard lock(mutex_);
  repair_ = repair;
  round_trips_s_ = 0.0;
  round_first_stroke_ = strokes_done_;
  if (round_end_ != Clock::time_point{}) {
    gaps_s_ += std::max(0.0, seconds(now - round_end_));
    ++gaps_;
  }
  round_start_ = now;
  last_state_ = now;
  in_container_ = false;
  in_round_ = true;
  round_plan_s_.reset();
  clock_seen_ = false;
}

void PaintPace::round_finished(Clock::time_point now) {
  const std::lock_guard lock(mutex_);
  if (!in_round_) {
    return;
  }
  const double round_s = std::max(0.0, seconds(now - round_start_));
  painting_s_ += round_s;
  const int strokes = strokes_done_ - round_first_stroke_;
  if (repair_ && strokes > 0) {
    last_round_per_stroke_ = std::max(0.0, round_s - round_trips_s_) / strokes;
  }
  round_end_ = now;
  in_round_ = false;
  if (clock_seen_) {
    finished_arm_s_ += std::max(0.0, clock_last_ - clock_first_);
    finished_wall_s_ += std::max(0.0, seconds(clock_last_wall_ - clock_first_wall_));
  }
}

void PaintPace::round_planned(double arm_seconds) {
  const std::lock_guard lock(mutex_);
  if (arm_seconds > 0.0) {
    round_plan_s_ = arm_seconds;
  }
}

void PaintPace::arm_state(Clock::time_point now, bool in_container,
                          std::optional<double> controller_time_s) {
  const std::lock_guard lock(mutex_);
  if (in_container_) {
    const double d = std::max(0.0, seconds(now - last_state_));
    trips_s_ += d;
    round_trips_s_ += d;
  }
  last_state_ = now;
  in_container_ = in_container;
  if (!in_round_ || !controller_time_s) {
    return;
  }
  if (!clock_seen_) {
    clock_seen_ = true;
    clock_first_ = *controller_time_s;
    clock_first_wall_ = now;
  }
  clock_last_ = *controller_time_s;
  clock_last_wall_ = now;
}

void PaintPace::progress(int strokes_done, int trips_done) {
  const std::lock_guard lock(mutex_);
  strokes_done_ = strokes_done;
  trips_done_ = trips_done;
}

double PaintPace::seconds_left(const Left& left, Clock::time_point now) const {
  const std::lock_guard lock(mutex_);
  if (const auto planned = planned_seconds_left(left, now)) {
    return *planned;
  }
  return measured_seconds_left(left, now);
}

std::optional<double> PaintPace::wall_per_arm_second() const {
  // A second of the arm's clock, at least, before its rate counts.
  constexpr double kEnoughArmSeconds = 1.0;
  double arm = finished_arm_s_, wall = finished_wall_s_;
  if (in_round_ && clock_seen_) {
    arm += std::max(0.0, clock_last_ - clock_first_);
    wall += std::max(0.0, seconds(clock_last_wall_ - clock_first_wall_));
  }
  if (arm < kEnoughArmSeconds) {
    return std::nullopt;
  }
  return wall / arm;
}

// The round's rest from its plan; a repair round's plan per stroke (its trips included) for the
// rounds to come, which are repairs too. Round 0's long strokes say little of a repair round's
// dabs, so in round 0 the rounds to come stay measured.
std::optional<double> PaintPace::planned_seconds_left(const Left& left,
                                                      Clock::time_point now) const {
  const auto rate = wall_per_arm_second();
  if (!in_round_ || !round_plan_s_ || !clock_seen_ || !rate) {
    return std::nullopt;
  }
  const double arm_left = std::max(0.0, *round_plan_s_ - (clock_last_ - clock_first_));
  const double round_left = std::max(0.0, arm_left * *rate - seconds(now - clock_last_wall_));
  const int rounds = std::max(0, left.rounds);
  if (rounds == 0) {
    return round_left;
  }
  if (!repair_ || left.strokes_planned_in_round <= 0) {
    Left later = left;
    later.strokes_in_round = 0;
    later.trips_in_round = 0;
    return round_left + measured_seconds_left(later, now);
  }
  const double per_stroke = *round_plan_s_ / left.strokes_planned_in_round * *rate;
  const double per_gap = gaps_ > 0 ? gaps_s_ / gaps_ : 0.0;
  return round_left + rounds * (per_stroke * std::max(0, left.strokes_per_round) + per_gap);
}

double PaintPace::measured_seconds_left(const Left& left, Clock::time_point now) const {
  const double painting =
      painting_s_ + (in_round_ ? std::max(0.0, seconds(now - round_start_)) : 0.0);
  const double trips = std::min(trips_s_, painting);
  const double per_trip = trips_done_ > 0 ? trips / trips_done_ : 0.0;
  const double per_stroke = strokes_done_ > 0 ? (painting - trips) / strokes_done_ : 0.0;
  // The rounds to come at a repair round's pace: the last one's, or this one's once it has
  // painted enough strokes to tell.
  double per_repair_stroke = last_round_per_stroke_ >= 0.0 ? last_round_per_stroke_ : per_stroke;
  constexpr int kEnough = 20;
  const int in_this_round = strokes_done_ - round_first_stroke_;
  if (repair_ && in_round_ && in_this_round >= kEnough) {
    per_repair_stroke = std::max(0.0, seconds(now - round_start_) - round_trips_s_) / in_this_round;
  }
  const double per_round_stroke = repair_ ? per_repair_stroke : per_stroke;
  const double per_gap = gaps_ > 0 ? gaps_s_ / gaps_ : 0.0;
  const double rounds = std::max(0, left.rounds);
  return per_round_stroke * std::max(0, left.strokes_in_round) +
         per_repair_stroke * rounds * std::max(0, left.strokes_per_round) +
         per_trip *
             (std::max(0, left.trips_in_round) + rounds * std::max(0, left.trips_per_round)) +
         per_gap * rounds;
}

double PaintPace::elapsed(Clock::time_point now) const {
  return std::max(0.0, seconds(now - start_));
}

std::optional<double> PaintPace::gap() const {
  const std::lock_guard lock(mutex_);
  if (gaps_ == 0) {
    return std::nullopt;
  }
  return gaps_s_ / gaps_;
}

}  // namespace easel::pipeline::stages::detail
