#include "easel/robot/motion_profile.hpp"

#include <algorithm>
#include <cmath>

namespace easel::robot {

double Trapezoid::duration_s() const {
  if (!(distance > 0.0)) return 0.0;
  const double ramp = speed * speed / acceleration;  // distance to speed up and slow down again
  if (distance >= ramp) return distance / speed + speed / acceleration;
  return 2.0 * std::sqrt(distance / acceleration);
}

double Trapezoid::position(double t) const {
  if (!(distance > 0.0) || t <= 0.0) return 0.0;
  const double total = duration_s();
  if (t >= total) return distance;
  const double peak = std::min(speed, std::sqrt(distance * acceleration));
  const double t_ramp = peak / acceleration;
  if (t < t_ramp) return 0.5 * acceleration * t * t;
  const double ramp_distance = 0.5 * peak * t_ramp;
  if (t < total - t_ramp) return ramp_distance + peak * (t - t_ramp);
  const double left = total - t;
  return distance - 0.5 * acceleration * left * left;
}

std::vector<PlannedMove> planned_moves(const ExecutionPlan& plan) {
  std::vector<PlannedMove> moves;
  bool first_of_plan = true;
  for (std::size_t s = 0; s < plan.segments.size(); ++s) {
    const auto& w = plan.segments[s].waypoints;
    std::size_t i = 0;
    while (i < w.size()) {
      PlannedMove m;
      m.segment = s;
      m.first = i;
      m.joint = w[i].joint_move || first_of_plan;
      first_of_plan = false;
      if (m.joint) {
        m.last = i;
        m.speed = plan.joint_speed_rad_s;
        m.acceleration = plan.joint_acceleration_rad_s2;
      } else {
        std::size_t j = i;
        while (j + 1 < w.size() && w[j].blend_mm > 0.0 && !w[j + 1].joint_move)
          ++j;
        m.last = j;
        m.speed = w[i].speed_mm_s;
        m.acceleration = w[i].acceleration_mm_s2;
        for (std::size_t k = i; k <= j; ++k) {
          m.speed = std::min(m.speed, w[k].speed_mm_s);
          m.acceleration = std::min(m.acceleration, w[k].acceleration_mm_s2);
        }
      }
      m.dwell_s = w[m.last].dwell_s;
      moves.push_back(m);
      i = m.last + 1;
    }
  }
  return moves;
}

double estimate_duration_s(const ExecutionPlan& plan, const JointTravel& joint_travel) {
  double total = 0.0;
  const Waypoint* previous = nullptr;
  for (const PlannedMove& m : planned_moves(plan)) {
    const auto& w = plan.segments[m.segment].waypoints;
    double distance = 0.0;
    if (m.joint) {
      distance = joint_travel(previous, w[m.first]);
    } else {
      Eigen::Vector3d from = previous != nullptr ? previous->position_mm : w[m.first].position_mm;
      for (std::size_t k = m.first; k <= m.last; ++k) {
        distance += (w[k].position_mm - from).norm();
        from = w[k].position_mm;
      }
    }
    total += Trapezoid{distance, m.speed, m.acceleration}.duration_s() + m.dwell_s;
    previous = &w[m.last];
  }
  return total;
}

}  // namespace easel::robot
