// Stage "background": the rough mask. With an empty-scene pair, 3D background subtraction of the
// scene disparity against the empty scene's; without one (or with method "depth-only"), the object
// is what stands in front of the support planes fitted on the scene disparity alone
// (perception/depth_foreground.hpp). The manifest records which ran (metrics.method).

#include "easel/perception/background_subtraction.hpp"
#include "easel/perception/depth_foreground.hpp"
#include "easel/perception/stereo_calibration.hpp"
#include "easel/pipeline/params.hpp"
#include "stages.hpp"
#include "stereo_artifacts.hpp"

namespace easel::pipeline::stages {
namespace {

namespace a = artifacts;

class BackgroundStage final : public Stage {
 public:
  [[nodiscard]] std::string name() const override { return "background"; }

  nlohmann::json configure(const nlohmann::json& section) override {
    ParamReader r(section, name());
    // Configuring again starts from the defaults, not from the last section's values.
    method_ = "auto";
    depth_options_ = {};
    min_depth_ = 0.0;
    max_depth_ = 0.0;
    perception::BackgroundSubtractionOptions o;
    double margin = o.margin;
    r.read<double>(
        "margin", margin, [](const double& v) { return v >= 0.0 && v < 1000.0; },
        "in [0, 1000) disparity pixels");
    o.margin = static_cast<float>(margin);
    r.read<double>(
        "min_background_validity", o.min_background_validity,
        [](const double& v) { return v >= 0.0 && v <= 1.0; }, "in [0, 1]");
    r.read<double>(
        "workspace_min_depth", min_depth_, [](const double& v) { return v >= 0.0; },
        ">= 0 (calibration units; 0 = no workspace gate)");
    r.read<double>(
        "workspace_max_depth", max_depth_, [](const double& v) { return v >= 0.0; },
        ">= 0 (calibration units; 0 = no workspace gate)");
    if ((min_depth_ > 0.0) != (max_depth_ > 0.0) ||
        (max_depth_ > 0.0 && max_depth_ <= min_depth_)) {
      throw ParamError(name() + ".workspace_max_depth",
                       "the workspace gate needs both workspace_min_depth and workspace_max_depth, "
                       "with min < max");
    }
    r.read<bool>("colour_cue", o.colour_cue);
    r.read<double>(
        "min_delta_e", o.min_delta_e, [](const double& v) { return v > 0.0; }, "> 0");
    r.read<int>(
        "open_iterations", o.open_iterations, [](const int& v) { return v >= 0 && v <= 50; },
        "in [0, 50]");
    r.read<int>(
        "close_iterations", o.close_iterations, [](const int& v) { return v >= 0 && v <= 50; },
        "in [0, 50]");
    r.read<double>(
        "min_component_fraction", o.min_component_fraction,
        [](const double& v) { return v >= 0.0 && v < 1.0; }, "in [0, 1)");
    r.read<bool>("fill_holes", o.fill_holes);
    r.read<std::string>(
        "method", method_,
        [](const std::string& v) { return v == "auto" || v == "empty-scene" || v == "depth-only"; },
        "\"auto\" (the empty scene when given, else depth only), \"empty-scene\" or "
        "\"depth-only\"");
    read_depth_only(r, o);
    r.finish();
    options_ = o;
    return r.resolved();
  }

  [[nodiscard]] bool applicable(const JobDirectory& dir, std::string& reason) const override {
    if (method_ != "empty-scene" || dir.has(a::kBackgroundDisparityRaw)) {
      return true;
    }
    reason =
        "method \"empty-scene\" needs an empty-scene pair (background_left / background_right), "
        "and none was given";
    return false;
  }

  void run(StageContext& ctx) override {
    auto& dir = ctx.dir();
    const auto gate = workspace_gate(dir);
    if (method_ == "depth-only" || !dir.has(a::kBackgroundDisparityRaw)) {
      run_depth_only(ctx, gate);
      return;
    }
    auto o = options_;
    o.unseen_gate = gate;
    const auto scene = perception::decode_disparity_16u(dir.read_image(a::kDisparityRaw));
    const auto model = perception::build_background_model(
        {perception::decode_disparity_16u(dir.read_image(a::kBackgroundDisparityRaw))});
    cv::Mat scene_bgr, background_bgr;
    if (o.colour_cue || o.colour_veto) {
      scene_bgr = dir.read_image(a::kView);
      background_bgr = dir.read_image(a::kBackgroundView);
    }
    const auto result = perception::subtract_background(scene, model, scene_bgr, background_bgr, o);
    ctx.write_image(a::kRoughMask, result.mask);
    ctx.write_image(a::kBackgroundDepth, result.background_depth);
    ctx.write_image(a::kForegroundDepth, result.foreground_depth);
    auto& m = ctx.metrics();
    m["foreground_fraction"] = result.foreground_fraction();
    m["components"] = result.components_kept;
    m["pixels_nearer"] = result.pixels_nearer;
    m["pixels_gated"] = result.pixels_gated;
    m["pixels_colour"] = result.pixels_colour;
    m["pixels_vetoed"] = result.pixels_vetoed;
    m["unseen_gate_disparity"] = {result.gate_used.min_disparity, result.gate_used.max_disparity};
    m["method"] = "empty-scene";
  }

 private:
  // The depth-only keys; margin, the clean-up and fill_holes are shared with the empty-scene path.
  void read_depth_only(ParamReader& r, const perception::BackgroundSubtractionOptions& shared) {
    auto& d = depth_options_;
    r.read<int>(
        "max_planes", d.max_planes, [](const int& v) { return v >= 0 && v <= 8; }, "in [0, 8]");
    double tolerance = d.plane_tolerance;
    r.read<double>(
        "plane_tolerance", tolerance, [](const double& v) { return v > 0.0 && v < 100.0; },
        "in (0, 100) disparity pixels");
    d.plane_tolerance = static_cast<float>(tolerance);
    r.read<double>(
        "min_plane_fraction", d.min_plane_fraction,
        [](const double& v) { return v > 0.0 && v < 1.0; }, "in (0, 1)");
    r.read<double>(
        "max_behind_ratio", d.max_behind_ratio,
        [](const double& v) { return v >= 0.0 && v <= 10.0; }, "in [0, 10]");
    r.read<double>(
        "component_depth_ratio", d.component_depth_ratio,
        [](const double& v) { return v > 0.0 && v <= 1.0; }, "in (0, 1]");
    r.read<bool>("photometric_veto", d.photometric_veto);
    r.read<double>(
        "veto_ratio", d.veto_ratio, [](const double& v) { return v > 0.0 && v <= 1.0; },
        "in (0, 1]");
    d.margin = shared.margin;
    d.open_iterations = shared.open_iterations;
    d.close_iterations = shared.close_iterations;
    d.min_component_fraction = shared.min_component_fraction;
    d.fill_holes = shared.fill_holes;
  }

  [[nodiscard]] std::optional<perception::DisparityGate> workspace_gate(
      const JobDirectory& dir) const {
    if (max_depth_ <= 0.0) {
      return std::nullopt;
    }
    if (!dir.has(a::kCalibration)) {
      throw std::runtime_error(
          "workspace_min_depth / workspace_max_depth need a calibration (depth comes from Q)");
    }
    const auto calibration = perception::parse_stereo_calibration(dir.read_text(a::kCalibration));
    return perception::disparity_gate_from_depth(calibration.Q, min_depth_, max_depth_);
  }

  void run_depth_only(StageContext& ctx, const std::optional<perception::DisparityGate>& gate) {
    auto o = depth_options_;
    o.gate = gate;
    const auto scene = perception::decode_disparity_16u(ctx.dir().read_image(a::kDisparityRaw));
    cv::Mat left, right;
    if (o.photometric_veto) {
      left = ctx.dir().read_image(a::kView);
      right = ctx.dir().read_image(a::kRectifiedRight);
    }
    const auto result = perception::find_foreground_from_depth(scene, o, left, right);
    ctx.write_image(a::kRoughMask, result.mask);
    ctx.write_image(a::kSupportPlanes, perception::render_support_planes(scene, result));
    ctx.write_image(a::kForegroundDepth, result.foreground_depth);
    auto& m = ctx.metrics();
    m["method"] = "depth-only";
    m["foreground_fraction"] = result.foreground_fraction();
    m["components"] = result.components_kept;
    m["pixels_in_front"] = result.pixels_in_front;
    m["pixels_vetoed"] = result.pixels_vetoed;
    m["nearest_disparity"] = result.nearest_disparity;
    auto planes = nlohmann::json::array();
    for (const auto& p : result.planes) {
      planes.push_back({{"disparity_per_px", {p.a, p.b}},
                        {"disparity_at_origin", p.c},
                        {"inlier_fraction", p.inlier_fraction},
                        {"behind_fraction", p.behind_fraction}});
    }
    m["support_planes"] = planes;
    if (result.planes.empty()) {
      const std::string warning =
          "no support plane (table, wall) was found in the disparity: the rough mask is the "
          "nearest "
          "region with a disparity, which is the object only if it is nearest; check "
          "disparity.png (a larger disparity.num_disparities when the object is missing there) or "
          "give an empty-scene pair";
      ctx.log(LogLevel::warning, warning);
      m["warning"] = warning;
    }
  }

  perception::BackgroundSubtractionOptions options_;
  perception::DepthForegroundOptions depth_options_;
  std::string method_ = "auto";
  double min_depth_ = 0.0;
  double max_depth_ = 0.0;
};

}  // namespace

std::unique_ptr<Stage> make_background_stage() {
  return std::make_unique<BackgroundStage>();
}

}  // namespace easel::pipeline::stages
