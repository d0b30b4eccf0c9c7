// "orientation": the boundary-gradient orientation field of the mask, rendered like the seed's
// Fig. 10. The planner recomputes the field at brush positions itself; these images are for people.

#include <chrono>

#include "easel/perception/orientation.hpp"
#include "easel/pipeline/params.hpp"
#include "stages/planning_inputs.hpp"
#include "stages/stages.hpp"

namespace easel::pipeline::stages {
namespace {

class OrientationStage final : public Stage {
 public:
  [[nodiscard]] std::string name() const override { return "orientation"; }

  nlohmann::json configure(const nlohmann::json& section) override {
    ParamReader r(section, name());
    r.read<double>(
        "smoothing_sigma_px", options_.samples.smoothing_sigma_px,
        [](const double& v) { return v >= 0.0; }, ">= 0");
    r.read<double>(
        "window_radius_px", options_.window_radius_px, [](const double& v) { return v >= 1.0; },
        ">= 1");
    r.read<double>(
        "window_growth", options_.window_growth, [](const double& v) { return v > 1.0; }, "> 1");
    r.read<double>(
        "max_window_radius_px", options_.max_window_radius_px,
        [](const double& v) { return v >= 0.0; }, ">= 0 (0 = the image diagonal)");
    r.finish();
    return r.resolved();
  }

  [[nodiscard]] bool applicable(const JobDirectory& dir, std::string& reason) const override {
    return detail::has_all(dir, {"mask.png"}, reason);
  }

  void run(StageContext& ctx) override {
    const cv::Mat mask = detail::read_mask(ctx.dir());
    const auto t0 = std::chrono::steady_clock::now();
    const perception::WindowedOrientationField field(mask, options_);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ctx.progress(0.3, "field built");
    ctx.write_image("orientation.png", perception::render_orientation(field, mask.size()));
    ctx.write_image("orientation_boundary.png",
                    perception::render_boundary_orientation(field.samples(), mask.size()));
    ctx.metrics()["boundary_samples"] = field.samples().size();
    ctx.metrics()["field_ms"] = ms;
  }

 private:
  perception::WindowedOrientationOptions options_;
};

}  // namespace

std::unique_ptr<Stage> make_orientation_stage() {
  return std::make_unique<OrientationStage>();
}

}  // namespace easel::pipeline::stages
