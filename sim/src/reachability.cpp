#include "easel/sim/reachability.hpp"

#include <algorithm>
#include <set>
#include <sstream>

namespace easel::sim {

std::string ReachabilityReport::summary() const {
  std::ostringstream s;
  if (ok()) return "all reachable";
  s << "unreachable strokes:";
  if (unreachable_strokes.empty()) s << " none";
  for (int k : unreachable_strokes)
    s << ' ' << k;
  std::size_t loose = 0;
  for (const auto& p : points)
    loose += p.stroke < 0 ? 1 : 0;
  if (loose > 0) s << "; " << loose << " travel points";
  if (!unreachable_pots.empty()) {
    s << "; pots:";
    for (int c : unreachable_pots)
      s << ' ' << c;
  }
  if (water_cup_unreachable) s << "; water cup";
  return s.str();
}

Eigen::Vector3d container_point(const Eigen::Vector3d& base, const Container& shape,
                                double depth_into_mm) {
  return base + Eigen::Vector3d::UnitZ() * (shape.depth_mm - depth_into_mm) / 1000.0;
}

ReachabilityReport check_reachability(const planning::Trajectory& trajectory, const Scene& scene,
                                      const Arm& arm, const ReachabilityOptions& options,
                                      const robot::StudioMoves& moves) {
  ReachabilityReport report;
  Eigen::VectorXd q = arm.home;
  auto reached = [&](const IkTarget& target, double& error) {
    const IkResult r = solve_ik(arm.chain, target, q, options.ik);
    error = r.position_error_m;
    const bool ok = r.position_error_m <= options.position_tolerance_m &&
                    r.axis_error_rad <= options.axis_tolerance_rad;
    if (ok) q = r.q;  // warm start the next point from the last good one
    return ok;
  };
  std::set<int> strokes, pots;
  bool wash_needed = false;
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  for (std::size_t m = 0; m < trajectory.motions.size(); ++m) {
    const planning::Motion& motion = trajectory.motions[m];
    if (motion.kind == planning::MotionKind::dip) {
      if (motion.colour >= 0) pots.insert(motion.colour);
      continue;
    }
    if (motion.kind == planning::MotionKind::wash) {
      wash_needed = true;
      continue;
    }
    for (std::size_t i = 0; i < motion.points.size(); ++i) {
      double error = 0.0;
      if (!reached(canvas_target(arm, scene.canvas, motion.points[i]), error)) {
        report.points.push_back({static_cast<int>(m), static_cast<int>(i), motion.stroke, error});
        if (motion.stroke >= 0) strokes.insert(motion.stroke);
      }
    }
  }
  for (int colour : pots) {
    const PaintPot* pot = nullptr;
    for (const auto& p : scene.paint_pots)
      pot = p.colour == colour ? &p : pot;
    double error = 0.0;
    if (pot == nullptr ||
        !reached(
            arm.world_target(
                container_point(pot->position_m, scene.pot, -moves.container_clearance_mm), down),
            error) ||
        !reached(arm.world_target(
                     container_point(pot->position_m, scene.pot, scene.pot.depth_mm * 0.5), down),
                 error)) {
      report.unreachable_pots.push_back(colour);
    }
  }
  if (wash_needed) {
    double error = 0.0;
    report.water_cup_unreachable =
        !reached(arm.world_target(container_point(scene.water_cup.position_m, scene.water_cup,
                                                  scene.water_cup.depth_mm * 0.5),
                                  down),
                 error);
  }
  report.unreachable_strokes.assign(strokes.begin(), strokes.end());
  return report;
}

}  // namespace easel::sim
