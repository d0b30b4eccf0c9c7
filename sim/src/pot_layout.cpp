#include "easel/sim/pot_layout.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace easel::sim {

Scene with_pots_for_colours(Scene scene, int colours) {
  std::vector<int> missing;
  for (int c = 0; c < colours; ++c) {
    const bool has = std::any_of(scene.paint_pots.begin(), scene.paint_pots.end(),
                                 [&](const PaintPot& p) { return p.colour == c; });
    if (!has) missing.push_back(c);
  }
  if (missing.empty()) return scene;
  const std::vector<PaintPot> row = scene.paint_pots;
  if (row.size() < 2) {
    throw std::invalid_argument("scene.paint_pots: " + std::to_string(colours) +
                                " colours need more pots, and fewer than two pots give no row to "
                                "repeat");
  }
  const Eigen::Vector3d along = row[1].position_m - row[0].position_m;
  const double spacing = along.norm();
  if (!(spacing > 0.0)) throw std::invalid_argument("scene.paint_pots: pots 0 and 1 coincide");
  Eigen::Vector3d across = Eigen::Vector3d::UnitZ().cross(along).normalized();
  const Eigen::Vector3d to_canvas = scene.canvas.pose.translation() - row[0].position_m;
  if (across.dot(to_canvas) > 0.0) across = -across;
  std::size_t slot = row.size();
  for (const int c : missing) {
    const std::size_t r = slot / row.size(), k = slot % row.size();
    PaintPot pot = row[k];
    pot.colour = c;
    pot.position_m = row[k].position_m + across * spacing * static_cast<double>(r);
    scene.paint_pots.push_back(pot);
    ++slot;
  }
  return scene;
}

}  // namespace easel::sim
