// "plan": strokes for the target (mask.png, labels.png, palette.json), ordered and with paint
// logistics: strokes.json (protocol/schemas/strokes.schema.json), strokes.svg and trajectory.json.

#include <chrono>
#include <nlohmann/json.hpp>

#include "easel/pipeline/errors.hpp"
#include "easel/pipeline/params.hpp"
#include "easel/planning/feedback.hpp"
#include "easel/planning/logistics.hpp"
#include "easel/planning/ordering.hpp"
#include "easel/planning/stroke_planner.hpp"
#include "easel/planning/strokes_io.hpp"
#include "easel/planning/trajectory_builder.hpp"
#include "stages/plan_settings.hpp"
#include "stages/planning_inputs.hpp"
#include "stages/stages.hpp"

namespace easel::pipeline::stages {
namespace {

class PlanStage final : public Stage {
 public:
  [[nodiscard]] std::string name() const override { return "plan"; }

  nlohmann::json configure(const nlohmann::json& section) override {
    ParamReader r(section, name());
    auto& s = settings_;
    auto positive = [](const double& v) { return v > 0.0; };
    r.read<double>("canvas_width_mm", s.canvas_width_mm, positive, "positive");
    r.read<double>("canvas_height_mm", s.canvas_height_mm, positive, "positive");
    r.read<double>(
        "margin_mm", s.margin_mm, [](const double& v) { return v >= 0.0; }, ">= 0");
    r.read<std::vector<double>>("radii_mm", s.planner.radii_mm);
    r.read<double>("k_region", s.planner.k_region);
    r.read<double>("step_factor", s.planner.step_factor);
    r.read<double>("start_spacing_factor", s.planner.start_spacing_factor);
    r.read<double>("max_spill_fraction", s.planner.max_spill_fraction);
    r.read<double>("min_stroke_gain_mm2", s.planner.min_gain_mm2);
    r.read<bool>("outline", s.planner.outline);
    r.read<double>("outline_radius_mm", s.planner.outline_radius_mm);
    r.read<std::string>("colour_order", s.colour_order);
    r.read<double>("dip_interval_mm", s.logistics.dip_interval_mm, positive, "positive");
    r.read<bool>("wash_between_colours", s.logistics.wash_between_colours);
    r.read<double>(
        "window_radius_px", s.window_radius_px, [](const double& v) { return v >= 0.0; },
        ">= 0 (0 = twice the largest brush radius)");
    r.read<int>("stroke_budget", s.stroke_budget);
    r.read<double>("travel_height_mm", s.tool.travel_height_mm);
    r.read<double>("hop_height_mm", s.tool.hop_height_mm);
    r.read<double>("approach_height_mm", s.tool.approach_height_mm);
    r.read<double>("contact_z_mm", s.tool.contact_z_mm);
    r.read<double>("paint_speed_mm_s", s.tool.paint_speed_mm_s, positive, "positive");
    r.read<double>("travel_speed_mm_s", s.tool.travel_speed_mm_s, positive, "positive");
    r.finish();
    try {
      s.finish();
    } catch (const std::invalid_argument& e) {
      throw ParamError(name(), e.what());
    }
    return r.resolved();
  }

  [[nodiscard]] bool applicable(const JobDirectory& dir, std::string& reason) const override {
    return detail::has_all(dir, {"mask.png", "labels.png", "palette.json"}, reason);
  }

  void run(StageContext& ctx) override {
    const auto target = detail::read_paint_target(ctx.dir());
    const auto& s = settings_;
    const auto mapping = planning::fit_image_to_canvas(target.mask.size(), s.canvas_width_mm,
                                                       s.canvas_height_mm, s.margin_mm);
    const auto t0 = std::chrono::steady_clock::now();
    const perception::WindowedOrientationField field(target.mask, s.orientation(mapping));
    planning::FeedbackOptions budget;
    budget.max_strokes = s.stroke_budget;
    auto strokes = planning::keep_best_strokes(
        planning::plan_strokes(target.labels, target.mask, target.palette, field, mapping,
                               s.planner_for(mapping)),
        static_cast<std::size_t>(planning::round0_strokes(budget)));
    const double plan_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ctx.progress(0.5, std::to_string(strokes.size()) + " strokes planned");
    planning::OrderingOptions unordered = s.ordering();
    unordered.optimise_travel = false;
    const double travel_unordered_mm = mapping.to_mm(
        planning::travel_length_px(planning::order_strokes(strokes, target.palette, unordered)));
    const auto schedule = planning::schedule_paint(
        planning::order_strokes(std::move(strokes), target.palette, s.ordering()), mapping,
        s.logistics);

    nlohmann::json summary = {{"strokes", schedule.strokes.size()},
                              {"dips", schedule.dips},
                              {"washes", schedule.washes},
                              {"paint_length_mm", schedule.paint_length_mm},
                              {"travel_mm", schedule.travel_mm},
                              {"travel_unordered_mm", travel_unordered_mm},
                              {"plan_ms", plan_ms},
                              {"planner", s.to_json(mapping)}};
    ctx.write_json("strokes.json",
                   planning::strokes_to_json(schedule, target.palette, mapping, summary));
    ctx.write_text("strokes.svg", planning::strokes_to_svg(schedule, target.palette, mapping));
    ctx.write_json("trajectory.json", planning::build_trajectory(schedule, mapping, s.tool));
    summary.erase("planner");
    ctx.metrics() = summary;
  }

 private:
  detail::PlanSettings settings_;
};

}  // namespace

std::unique_ptr<Stage> make_plan_stage() {
  return std::make_unique<PlanStage>();
}

}  // namespace easel::pipeline::stages
