#pragma once
// How long the rest of a painting on an arm takes, from how it has gone so far. Strokes and trips
// to the pots are timed apart: a repair round is mostly short dabs, yet it dips and washes for
// every colour as round 0 does, so a pace per stroke alone is off by half at the start of round 1.
// Also timed: the pause between rounds (sensing the canvas, planning the repairs). When the arm
// says how long a round's plan takes on its own clock (its motion profiles, within 1 % of the
// simulator's run) and reports that clock, the round's rest and the repair rounds to come are
// read from the plan instead, at the rate the arm's clock runs against the wall (1 for a real
// arm; a paced or free-running simulator otherwise). Thread-safe: the arm's callbacks may come
// from its driver's thread.

#include <chrono>
#include <mutex>
#include <optional>

namespace easel::pipeline::stages::detail {

class PaintPace {
 public:
  using Clock = std::chrono::steady_clock;

  explicit PaintPace(Clock::time_point start = Clock::now());

  /// `repair`: a feedback round (not round 0).
  void round_started(Clock::time_point now, bool repair);
  void round_finished(Clock::time_point now);
  /// The current round's plan takes `arm_seconds` on the arm's clock.
  void round_planned(double arm_seconds);
  /// Every arm state: the time since the previous one counts as a trip to the pots when the
  /// previous one was in a dip or a wash (`in_container`).
  /// `controller_time_s`: the arm's clock (ArmState::controller_time_s) at `now`, for arms that
  /// tell their plan's duration (round_planned).
  void arm_state(Clock::time_point now, bool in_container,
                 std::optional<double> controller_time_s = std::nullopt);
  /// Strokes, and dips and washes, done in all rounds so far.
  void progress(int strokes_done, int trips_done);

  struct Left {
    int strokes_in_round = 0;  ///< of the current round, still to paint
    int trips_in_round = 0;    ///< dips and washes of the current round still to come
    int rounds = 0;            ///< feedback rounds after this one
    int strokes_per_round = 0;
    int trips_per_round = 0;           ///< of each round to come
    int strokes_planned_in_round = 0;  ///< the current round's plan, done or not
  };
  /// Seconds still to go, before what the stage does after its last stroke.
  [[nodiscard]] double seconds_left(const Left& left, Clock::time_point now) const;
  /// Seconds since the start.
  [[nodiscard]] double elapsed(Clock::time_point now) const;
  /// The mean pause between two rounds (sensing the canvas, planning), when there was one.
  [[nodiscard]] std::optional<double> gap() const;

 private:
  [[nodiscard]] double measured_seconds_left(const Left& left, Clock::time_point now) const;
  [[nodiscard]] std::optional<double> planned_seconds_left(const Left& left,
                                                           Clock::time_point now) const;
  /// Wall seconds per second of the arm's clock, from what the rounds have run so far.
  [[nodiscard]] std::optional<double> wall_per_arm_second() const;

  mutable std::mutex mutex_;
  Clock::time_point start_;
  Clock::time_point round_start_{};
  Clock::time_point round_end_{};
  Clock::time_point last_state_{};
  bool in_container_ = false;
  bool in_round_ = false;
  bool repair_ = false;
  double painting_s_ = 0.0;  // in finished rounds
  double trips_s_ = 0.0;
  // The current round's own figures: a repair round's strokes are quicker than round 0's (dabs
  // against long strokes), and the rounds to come are repairs too.
  double round_trips_s_ = 0.0;
  int round_first_stroke_ = 0;           // strokes done before this round
  double last_round_per_stroke_ = -1.0;  // of the previous repair round; < 0 = none
  double gaps_s_ = 0.0;
  int gaps_ = 0;
  int strokes_done_ = 0;
  int trips_done_ = 0;
  // The plan and the arm's clock, for arms that tell them.
  std::optional<double> round_plan_s_;
  bool clock_seen_ = false;  // in this round
  double clock_first_ = 0.0, clock_last_ = 0.0;
  Clock::time_point clock_first_wall_{}, clock_last_wall_{};
  double finished_arm_s_ = 0.0, finished_wall_s_ = 0.0;  // clocked time of finished rounds
};

}  // namespace easel::pipeline::stages::detail
