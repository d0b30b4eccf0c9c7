#include "easel/robot/studio.hpp"

#include <cmath>
#include <cstdio>

namespace easel::robot {

std::string fixed_brush_problem(const StudioLayout& studio, const Eigen::Vector3d& brush_axis) {
  constexpr double kMinCosine = 0.99;                                        // 8.1 degrees
  const auto shown = [](double v) { return std::abs(v) < 5e-3 ? 0.0 : v; };  // no "-0.00"
  char axis[96];
  std::snprintf(axis, sizeof axis, "[%.2f, %.2f, %.2f]", shown(brush_axis.x()),
                shown(brush_axis.y()), shown(brush_axis.z()));
  const std::string brush = std::string("the brush cannot turn (it points along ") + axis +
                            " in the base frame: straight down -Z on a gantry)";
  if (studio.canvas.axes.col(2).dot(brush_axis) < kMinCosine) {
    return brush +
           ", but the studio's canvas normal (into the canvas) is not within 8 degrees of it: is "
           "the canvas flat on the bed?";
  }
  if (studio.container_axes.col(2).dot(brush_axis) < kMinCosine) {
    return brush + ": container_rotation_vector must keep the tool z along it";
  }
  return {};
}

}  // namespace easel::robot
