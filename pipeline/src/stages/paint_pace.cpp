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
}

void PaintPace::arm_state(Clock::time_point now, bool in_container) {
  const std::lock_guard lock(mutex_);
  if (in_container_) {
    const double d = std::max(0.0, seconds(now - last_state_));
    trips_s_ += d;
    round_trips_s_ += d;
  }
  last_state_ = now;
  in_container_ = in_container;
}

void PaintPace::progress(int strokes_done, int trips_done) {
  const std::lock_guard lock(mutex_);
  strokes_done_ = strokes_done;
  trips_done_ = trips_done;
}

double PaintPace::seconds_left(const Left& left, Clock::time_point now) const {
  const std::lock_guard lock(mutex_);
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
