// The GRBL driver's checks of `$$` against what it needs and against the studio.

#include <cmath>
#include <cstdio>
#include <vector>

#include "grbl_driver_detail.hpp"

namespace easel::robot::detail {
namespace {

std::string mm(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3f", v);
  return buffer;
}

struct Place {
  std::string name;
  Eigen::Vector3d position_mm;
};

/// The studio's fixed places: the canvas corners, and each container's rim, approach point and
/// bottom of its dip.
std::vector<Place> studio_places(const StudioLayout& s) {
  std::vector<Place> places;
  if (s.canvas_width_mm > 0.0 && s.canvas_height_mm > 0.0) {
    const double w = s.canvas_width_mm;
    const double h = s.canvas_height_mm;
    places.push_back({"canvas top-left corner", s.canvas.to_base(0, 0, 0)});
    places.push_back({"canvas top-right corner", s.canvas.to_base(w, 0, 0)});
    places.push_back({"canvas bottom-left corner", s.canvas.to_base(0, h, 0)});
    places.push_back({"canvas bottom-right corner", s.canvas.to_base(w, h, 0)});
    places.push_back({"the lift off the canvas",
                      s.canvas.to_base(0, 0, 0) - s.canvas_clearance_mm * s.canvas.axes.col(2)});
  }
  const Eigen::Vector3d down = s.container_axes.col(2);
  auto container = [&](const std::string& name, const Eigen::Vector3d& rim, double depth) {
    places.push_back({name, rim});
    places.push_back({name + " approach", rim - s.container_clearance_mm * down});
    places.push_back({name + " bottom", rim + depth * down});
  };
  for (std::size_t i = 0; i < s.paint_pots_mm.size(); ++i) {
    container("paint_pots_mm[" + std::to_string(i) + "]", s.paint_pots_mm[i], s.dip_depth_mm);
  }
  if (s.water_mm) {
    container("water_mm", *s.water_mm, s.dip_depth_mm);
  }
  if (s.dry_mm) {
    container("dry_mm", *s.dry_mm, s.dry_press_mm);
  }
  return places;
}

std::string check_studio_travel(const StudioLayout& studio, const grbl::TravelLimits& limits) {
  static constexpr char kAxes[] = {'X', 'Y', 'Z'};
  for (const Place& p : studio_places(studio)) {
    for (int a = 0; a < 3; ++a) {
      const double v = p.position_mm[a];
      if (v >= limits.min_mm[a] - 1e-6 && v <= limits.max_mm[a] + 1e-6) {
        continue;
      }
      return "the studio's " + p.name + " is at " + kAxes[a] + "=" + mm(v) +
             " mm, outside the machine's " + kAxes[a] + " travel [" + mm(limits.min_mm[a]) + ", " +
             mm(limits.max_mm[a]) + "] ($" + std::to_string(grbl::setting::max_travel_x + a) + ")";
    }
  }
  return {};
}

}  // namespace

std::string check_settings(const grbl::Settings& settings, const GrblDriverOptions& options,
                           Capabilities& caps) {
  if (settings.values.empty()) {
    return "GRBL answered $$ without any setting";
  }
  if (settings.get(grbl::setting::report_inches).value_or(0.0) != 0.0) {
    return "GRBL reports in inches ($13=1): set $13=0 (the driver reads millimetres)";
  }
  double slowest_mm_min = 0.0;
  for (int a = 0; a < 3; ++a) {
    const int steps_n = grbl::setting::steps_per_mm_x + a;
    const auto steps = settings.get(steps_n);
    if (!steps || !(*steps > 0.0)) {
      return "GRBL setting $" + std::to_string(steps_n) + " (steps/mm) is missing or not > 0";
    }
    if (1.0 / *steps > options.max_step_mm) {
      return "GRBL $" + std::to_string(steps_n) + "=" + mm(*steps) + " steps/mm: a step of " +
             mm(1.0 / *steps) + " mm is coarser than max_step_mm " + mm(options.max_step_mm);
    }
    const auto rate = settings.get(grbl::setting::max_rate_x + a);
    if (rate && *rate > 0.0 && (slowest_mm_min == 0.0 || *rate < slowest_mm_min)) {
      slowest_mm_min = *rate;
    }
  }
  if (slowest_mm_min > 0.0) {
    caps.max_tool_speed_mm_s = std::min(caps.max_tool_speed_mm_s, slowest_mm_min / 60.0);
  }
  if (options.home && settings.get(grbl::setting::homing).value_or(0.0) == 0.0) {
    return "home=1 needs homing enabled on the controller ($22=1; it is 0)";
  }
  if (options.travel == GrblTravel::unchecked) {
    return {};
  }
  grbl::TravelLimits limits;
  try {
    limits = grbl::travel_limits(settings, options.travel == GrblTravel::positive);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  caps.reach_mm = (limits.max_mm - limits.min_mm).norm();
  return check_studio_travel(options.studio, limits);
}

}  // namespace easel::robot::detail
