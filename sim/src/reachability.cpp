#include "easel/sim/reachability.hpp"

#include <algorithm>
#include <array>
#include <set>
#include <sstream>

#include "easel/planning/trajectory_builder.hpp"

namespace easel::sim {

namespace {

// "4, 17-18, 30-1200": sorted distinct indices as ranges, at most `max_ranges` of them.
std::string index_ranges(const std::vector<int>& sorted, std::size_t max_ranges = 8) {
  std::ostringstream s;
  std::size_t ranges = 0;
  std::size_t i = 0;
  while (i < sorted.size()) {
    std::size_t j = i;
    while (j + 1 < sorted.size() && sorted[j + 1] == sorted[j] + 1) {
      ++j;
    }
    if (ranges == max_ranges) {
      std::size_t rest = 0;
      for (std::size_t k = i; k < sorted.size(); ++k) {
        rest += k == i || sorted[k] != sorted[k - 1] + 1 ? 1 : 0;
      }
      s << ", … and " << rest << " more range" << (rest == 1 ? "" : "s");
      break;
    }
    s << (ranges > 0 ? ", " : "") << sorted[i];
    if (j > i) {
      s << '-' << sorted[j];
    }
    ++ranges;
    i = j + 1;
  }
  return s.str();
}

}  // namespace

std::string ReachabilityReport::summary() const {
  if (ok()) {
    return "all reachable";
  }
  std::ostringstream s;
  const std::size_t n = unreachable_strokes.size();
  if (n == 0) {
    s << "no unreachable strokes";
  } else {
    s << n << " unreachable stroke" << (n == 1 ? "" : "s") << " ("
      << index_ranges(unreachable_strokes) << ")";
  }
  std::size_t loose = 0;
  for (const auto& p : points) {
    loose += p.stroke < 0 ? 1 : 0;
  }
  if (loose > 0) {
    s << "; " << loose << " travel points";
  }
  if (!unreachable_pots.empty()) {
    s << "; pots: " << index_ranges(unreachable_pots);
  }
  if (water_cup_unreachable) {
    s << "; water cup";
  }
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
    if (ok) {
      q = r.q;  // warm start the next point from the last good one
    }
    return ok;
  };
  std::set<int> strokes, pots;
  bool wash_needed = false;
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  for (std::size_t m = 0; m < trajectory.motions.size(); ++m) {
    const planning::Motion& motion = trajectory.motions[m];
    if (motion.kind == planning::MotionKind::dip) {
      if (motion.colour >= 0) {
        pots.insert(motion.colour);
      }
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
        if (motion.stroke >= 0) {
          strokes.insert(motion.stroke);
        }
      }
    }
  }
  for (int colour : pots) {
    const PaintPot* pot = nullptr;
    for (const auto& p : scene.paint_pots) {
      pot = p.colour == colour ? &p : pot;
    }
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

ReachabilityReport check_workspace(const Scene& scene, const Arm& arm,
                                   const ReachabilityOptions& options,
                                   const robot::StudioMoves& moves) {
  const planning::ToolPathOptions heights;
  const double w = scene.canvas.width_mm;
  const double h = scene.canvas.height_mm;
  planning::Trajectory corners;
  corners.canvas_width_mm = w;
  corners.canvas_height_mm = h;
  const std::array<std::pair<double, double>, 4> at = {{{0.0, 0.0}, {w, 0.0}, {w, h}, {0.0, h}}};
  for (int k = 0; k < 4; ++k) {
    const auto [x, y] = at[static_cast<std::size_t>(k)];
    corners.motions.push_back({planning::MotionKind::approach,
                               {{x, y, heights.approach_height_mm}, {x, y, heights.contact_z_mm}},
                               heights.approach_speed_mm_s,
                               k,
                               -1});
  }
  for (const PaintPot& pot : scene.paint_pots) {
    corners.motions.push_back({planning::MotionKind::dip, {}, 50.0, -1, pot.colour});
  }
  corners.motions.push_back({planning::MotionKind::wash, {}, 50.0, -1, -1});
  return check_reachability(corners, scene, arm, options, moves);
}

}  // namespace easel::sim
