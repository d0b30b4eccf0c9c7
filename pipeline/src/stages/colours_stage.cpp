// Stage "colours": the colours the robot will paint the object with (paper Section III). Reduces
// the colours of view.png inside mask.png (when present) and writes palette.json, reduced.png and
// labels.png. With a paint set, each palette colour also names the nearest real paint and its
// CIEDE2000 residual.
//
// params.json section "colours" (defaults in brackets):
//   method ["sub-mdc+k"]: sub-mdc+k | mdc+k | mdc+k-naive | kmeans | quality
//   space ["lab"]: lab | rgb              k [16]: 1..255
//   kmeans_passes [1]                     order ["forward-backward"]: forward | forward-backward
//   auto_k [false]: choose the smallest k with p99 ΔE2000 < target_p99_de2000 [10.0], up to max_k
//   [64] paints [null]: a paint set {"name"?, "paints": [{"name", "srgb" | "lab"}]}
//   (paint_mapping.hpp)

#include <opencv2/imgproc.hpp>
#include <optional>

#include "easel/perception/colour_reduction.hpp"
#include "easel/perception/paint_mapping.hpp"
#include "easel/pipeline/params.hpp"
#include "stages.hpp"

namespace easel::pipeline::stages {
namespace {

class ColoursStage final : public Stage {
 public:
  [[nodiscard]] std::string name() const override { return "colours"; }

  nlohmann::json configure(const nlohmann::json& section) override {
    ParamReader r(section, name());
    std::string method = perception::to_string(options_.method);
    std::string space = perception::to_string(options_.space);
    std::string order = "forward-backward";
    r.read<std::string>(
        "method", method,
        [](const std::string& m) {
          try {
            (void)perception::parse_colour_reduction_method(m);
            return true;
          } catch (const std::invalid_argument&) {
            return false;
          }
        },
        "one of sub-mdc+k, mdc+k, mdc+k-naive, kmeans, quality");
    r.read<std::string>(
        "space", space, [](const std::string& s) { return s == "lab" || s == "rgb"; },
        "lab or rgb");
    r.read<int>(
        "k", options_.k, [](int k) { return k >= 1 && k <= 255; }, "in 1..255");
    r.read<int>(
        "kmeans_passes", options_.kmeans_passes, [](int p) { return p >= 0 && p <= 1000; },
        "in 0..1000");
    r.read<std::string>(
        "order", order,
        [](const std::string& o) { return o == "forward" || o == "forward-backward"; },
        "forward or forward-backward");
    r.read<bool>("auto_k", auto_k_);
    r.read<double>(
        "target_p99_de2000", auto_options_.target_p99_delta_e2000, [](double t) { return t > 0; },
        "positive");
    r.read<int>(
        "max_k", auto_options_.max_k, [](int k) { return k >= 1 && k <= 255; }, "in 1..255");
    nlohmann::json paints;
    r.read<nlohmann::json>("paints", paints);
    r.finish();
    options_.method = perception::parse_colour_reduction_method(method);
    options_.space = perception::parse_clustering_space(space);
    options_.order = order == "forward" ? perception::PassOrder::kForward
                                        : perception::PassOrder::kForwardBackward;
    try {
      perception::validate(options_);
    } catch (const std::invalid_argument& e) {
      throw ParamError(name() + ".kmeans_passes", e.what());
    }
    paints_.reset();
    if (!paints.is_null()) {
      try {
        paints_ = perception::parse_paint_set(paints);
      } catch (const std::invalid_argument& e) {
        throw ParamError(name() + ".paints", e.what());
      }
    }
    return r.resolved();
  }

  [[nodiscard]] bool applicable(const JobDirectory& dir, std::string& reason) const override {
    reason = "no view.png (the rectify stage writes it)";
    return dir.has("view.png");
  }

  void run(StageContext& ctx) override {
    const cv::Mat view = ctx.dir().read_image("view.png");
    if (view.type() != CV_8UC3) throw std::runtime_error("view.png must be an 8-bit colour image");
    cv::Mat mask;
    if (ctx.dir().has("mask.png")) {
      mask = ctx.dir().read_image("mask.png");
      if (mask.channels() == 3) cv::cvtColor(mask, mask, cv::COLOR_BGR2GRAY);
      if (mask.type() != CV_8UC1) throw std::runtime_error("mask.png must be an 8-bit image");
    }
    ctx.progress(0.1, "reducing colours");
    perception::ColourReduction r;
    nlohmann::json out = nlohmann::json::object();
    if (auto_k_) {
      auto a = perception::reduce_colours_auto(view, mask, options_, auto_options_);
      out["auto_k"] = {{"k", a.k},
                       {"met_target", a.met_target},
                       {"p99_de2000", a.p99_delta_e2000},
                       {"target_p99_de2000", auto_options_.target_p99_delta_e2000}};
      ctx.metrics()["p99_de2000"] = a.p99_delta_e2000;
      r = std::move(a.reduction);
    } else {
      r = perception::reduce_colours(view, mask, options_);
    }
    ctx.progress(0.8, "writing the palette");
    std::vector<perception::PaintMatch> matches;
    if (paints_) matches = perception::map_palette_to_paints(r.palette, *paints_);
    out["method"] = perception::to_string(options_.method);
    out["space"] = perception::to_string(options_.space);
    out["masked"] = !mask.empty();
    nlohmann::json colours = nlohmann::json::array();
    double worst_residual = 0.0;
    for (std::size_t i = 0; i < r.palette.size(); ++i) {
      const auto& e = r.palette[i];
      nlohmann::json c = {{"index", i},
                          {"lab", {e.lab.L, e.lab.a, e.lab.b}},
                          {"srgb", {e.srgb[0], e.srgb[1], e.srgb[2]}},
                          {"pixels", e.pixel_count},
                          {"share", e.share}};
      if (paints_) {
        c["paint"] = paints_->paints[matches[i].paint].name;
        c["paint_delta_e2000"] = matches[i].delta_e2000;
        worst_residual = std::max(worst_residual, matches[i].delta_e2000);
      }
      colours.push_back(c);
    }
    out["colours"] = colours;
    if (paints_) out["paint_set"] = paints_->name;
    ctx.write_json("palette.json", out);
    ctx.write_image("reduced.png", r.reduced);
    ctx.write_image("labels.png", r.labels);
    ctx.metrics()["colours"] = r.palette.size();
    if (paints_) ctx.metrics()["worst_paint_delta_e2000"] = worst_residual;
    ctx.snapshot(r.reduced);
  }

 private:
  perception::ColourReductionOptions options_;
  bool auto_k_ = false;
  perception::AutoColourCountOptions auto_options_;
  std::optional<perception::PaintSet> paints_;
};

}  // namespace

std::unique_ptr<Stage> make_colours_stage() {
  return std::make_unique<ColoursStage>();
}

}  // namespace easel::pipeline::stages
