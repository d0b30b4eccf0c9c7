#pragma once
// The plan stage's settings, and how the paint stage gets the same planner back from strokes.json
// (its feedback rounds must plan exactly like the open-loop plan did).

#include <nlohmann/json.hpp>
#include <string>

#include "easel/perception/orientation.hpp"
#include "easel/planning/canvas_mapping.hpp"
#include "easel/planning/logistics.hpp"
#include "easel/planning/ordering.hpp"
#include "easel/planning/stroke_planner.hpp"
#include "easel/planning/trajectory_builder.hpp"

namespace easel::pipeline::stages::detail {

struct PlanSettings {
  double canvas_width_mm = 400.0;
  double canvas_height_mm = 300.0;
  double margin_mm = 10.0;
  planning::StrokePlannerOptions planner = [] {
    planning::StrokePlannerOptions o;
    o.radii_mm = {6.0, 3.0, 1.5};
    return o;
  }();
  std::string colour_order = "light_to_dark";
  planning::PaintLogisticsOptions logistics;
  double window_radius_px = 0.0;  ///< 0 = twice the largest brush radius
  planning::ToolPathOptions tool;
  /// Strokes of the whole painting, feedback rounds included (0 = no limit): the plan keeps its
  /// planning::round0_strokes() most useful ones, the paint stage's rounds share the rest.
  int stroke_budget = 0;

  /// Checks everything that does not need the image; throws std::invalid_argument naming the field.
  void finish();
  /// The planner options with the stroke length limited so that a stroke fits in one dip.
  [[nodiscard]] planning::StrokePlannerOptions planner_for(const planning::CanvasMapping& m) const;
  [[nodiscard]] perception::WindowedOrientationOptions orientation(
      const planning::CanvasMapping& m) const;
  [[nodiscard]] planning::OrderingOptions ordering() const;
  [[nodiscard]] nlohmann::json to_json(const planning::CanvasMapping& m) const;
  /// Inverse of to_json, for the paint stage. Throws std::invalid_argument naming the field.
  static PlanSettings from_json(const nlohmann::json& j);
};

}  // namespace easel::pipeline::stages::detail
