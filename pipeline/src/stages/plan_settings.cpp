#include "stages/plan_settings.hpp"

#include <algorithm>
#include <stdexcept>

namespace easel::pipeline::stages::detail {

void PlanSettings::finish() {
  planning::CanvasMapping probe;
  probe.image_size = {1, 1};
  probe.canvas_width_mm = canvas_width_mm;
  probe.canvas_height_mm = canvas_height_mm;
  probe.mm_per_px = 1.0;
  planner.colour_order = planning::colour_order_from_string(colour_order);
  planning::validate(planner, probe);
  planning::validate(tool);
  if (!(logistics.dip_interval_mm > 2.0 * planner.radii_mm.front())) {
    throw std::invalid_argument("dip_interval_mm must exceed the largest brush diameter");
  }
  if (!(window_radius_px >= 0.0)) {
    throw std::invalid_argument("window_radius_px must be >= 0");
  }
  if (stroke_budget < 0) {
    throw std::invalid_argument("stroke_budget must be >= 0 (0 = no limit)");
  }
}

planning::StrokePlannerOptions PlanSettings::planner_for(const planning::CanvasMapping&) const {
  planning::StrokePlannerOptions o = planner;
  // A stroke plus its touch-down must fit in one load: no dip falls inside a stroke.
  o.max_stroke_length_mm =
      std::min(o.max_stroke_length_mm, logistics.dip_interval_mm - 2.0 * o.radii_mm.front());
  return o;
}

perception::WindowedOrientationOptions PlanSettings::orientation(
    const planning::CanvasMapping& m) const {
  perception::WindowedOrientationOptions o;
  o.window_radius_px = window_radius_px > 0.0
                           ? window_radius_px
                           : std::max(1.0, 2.0 * m.to_px(planner.radii_mm.front()));
  return o;
}

planning::OrderingOptions PlanSettings::ordering() const {
  planning::OrderingOptions o;
  o.colours = planning::colour_order_from_string(colour_order);
  return o;
}

nlohmann::json PlanSettings::to_json(const planning::CanvasMapping& m) const {
  const auto p = planner_for(m);
  return {{"radii_mm", p.radii_mm},
          {"k_region", p.k_region},
          {"step_factor", p.step_factor},
          {"start_spacing_factor", p.start_spacing_factor},
          {"max_spill_fraction", p.max_spill_fraction},
          {"min_stroke_gain_mm2", p.min_gain_mm2},
          {"max_stroke_length_mm", p.max_stroke_length_mm},
          {"outline", p.outline},
          {"outline_radius_mm", p.outline_radius_mm},
          {"colour_order", colour_order},
          {"dip_interval_mm", logistics.dip_interval_mm},
          {"wash_between_colours", logistics.wash_between_colours},
          {"window_radius_px", orientation(m).window_radius_px},
          {"stroke_budget", stroke_budget},
          {"tool",
           {{"travel_height_mm", tool.travel_height_mm},
            {"hop_height_mm", tool.hop_height_mm},
            {"approach_height_mm", tool.approach_height_mm},
            {"contact_z_mm", tool.contact_z_mm},
            {"travel_speed_mm_s", tool.travel_speed_mm_s},
            {"approach_speed_mm_s", tool.approach_speed_mm_s},
            {"paint_speed_mm_s", tool.paint_speed_mm_s}}}};
}

PlanSettings PlanSettings::from_json(const nlohmann::json& j) {
  PlanSettings s;
  try {
    s.planner.radii_mm = j.at("radii_mm").get<std::vector<double>>();
    s.planner.k_region = j.at("k_region").get<double>();
    s.planner.step_factor = j.at("step_factor").get<double>();
    s.planner.start_spacing_factor = j.at("start_spacing_factor").get<double>();
    s.planner.max_spill_fraction = j.at("max_spill_fraction").get<double>();
    s.planner.min_gain_mm2 = j.value("min_stroke_gain_mm2", 0.0);  // none before it existed
    s.planner.max_stroke_length_mm = j.at("max_stroke_length_mm").get<double>();
    s.planner.outline = j.at("outline").get<bool>();
    s.planner.outline_radius_mm = j.at("outline_radius_mm").get<double>();
    s.colour_order = j.at("colour_order").get<std::string>();
    s.planner.colour_order = planning::colour_order_from_string(s.colour_order);
    s.logistics.dip_interval_mm = j.at("dip_interval_mm").get<double>();
    s.logistics.wash_between_colours = j.at("wash_between_colours").get<bool>();
    s.window_radius_px = j.at("window_radius_px").get<double>();
    s.stroke_budget = j.value("stroke_budget", 0);  // plans written before budgets had none
    // Plans written before the tool path was recorded used the defaults.
    if (j.contains("tool")) {
      const auto& t = j.at("tool");
      s.tool.travel_height_mm = t.at("travel_height_mm").get<double>();
      s.tool.approach_height_mm = t.at("approach_height_mm").get<double>();
      // Plans written before hops went up to the travel height between every two strokes.
      s.tool.hop_height_mm = t.value("hop_height_mm", s.tool.travel_height_mm);
      s.tool.contact_z_mm = t.at("contact_z_mm").get<double>();
      s.tool.travel_speed_mm_s = t.at("travel_speed_mm_s").get<double>();
      s.tool.approach_speed_mm_s = t.at("approach_speed_mm_s").get<double>();
      s.tool.paint_speed_mm_s = t.at("paint_speed_mm_s").get<double>();
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("strokes.json: summary.planner: ") + e.what());
  }
  return s;
}

}  // namespace easel::pipeline::stages::detail
