#include "easel/sim/studio_layout.hpp"

#include <algorithm>
#include <limits>

#include "easel/sim/reachability.hpp"

namespace easel::sim {

robot::StudioLayout studio_layout(const Scene& scene, const Arm& arm,
                                  const robot::StudioMoves& moves) {
  robot::StudioLayout layout;
  static_cast<robot::StudioMoves&>(layout) = moves;
  const Eigen::Isometry3d to_base = arm.base_pose.inverse();
  auto base_mm = [&](const Eigen::Vector3d& world_m) -> Eigen::Vector3d {
    return to_base * world_m * 1000.0;
  };
  layout.canvas.origin_mm = base_mm(scene.canvas.pose.translation());
  layout.canvas.axes = to_base.linear() * scene.canvas.pose.linear();
  layout.canvas_width_mm = scene.canvas.width_mm;
  layout.canvas_height_mm = scene.canvas.height_mm;
  int colours = 0;
  for (const auto& pot : scene.paint_pots)
    colours = std::max(colours, pot.colour + 1);
  layout.paint_pots_mm.assign(static_cast<std::size_t>(colours),
                              Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  for (const auto& pot : scene.paint_pots) {
    if (pot.colour >= 0) {
      layout.paint_pots_mm[static_cast<std::size_t>(pot.colour)] =
          base_mm(container_point(pot.position_m, scene.pot, 0.0));
    }
  }
  layout.water_mm = base_mm(container_point(scene.water_cup.position_m, scene.water_cup, 0.0));
  // The brush straight down at the containers, as the scene's world z is up.
  layout.container_axes = to_base.linear() * Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  return layout;
}

}  // namespace easel::sim
