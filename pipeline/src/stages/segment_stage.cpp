// Stage "segment": CIFS on the view image with the trimap of the stages before it.
// Reads view.png (8-bit BGR) and trimap.png (0 sure background, 128 unknown, 255 sure foreground);
// writes mask.png (0/255), alpha.png (0..255; the mask unless mode is "matting") and state.png (a
// colour picture of why each pixel got its label).

#include <stdexcept>

#include "easel/perception/segmentation.hpp"
#include "easel/pipeline/errors.hpp"
#include "easel/pipeline/params.hpp"
#include "stages/stages.hpp"

namespace easel::pipeline::stages {
namespace {

class SegmentStage final : public Stage {
 public:
  [[nodiscard]] std::string name() const override { return "segment"; }

  nlohmann::json configure(const nlohmann::json& section) override {
    ParamReader r(section, name());
    perception::SegmentationOptions o;
    std::string mode = to_string(o.mode);
    r.read<std::string>(
        "mode", mode,
        [](const std::string& m) { return m == "normal" || m == "multi_cut" || m == "matting"; },
        "\"normal\", \"multi_cut\" or \"matting\"");
    o.mode = perception::segmentation_mode_from_string(mode);
    r.read("edge_sigma", o.edge_sigma);
    r.read("edge_gate", o.edge_gate);
    r.read("edge_gate_growth", o.edge_gate_growth);
    r.read("local_threshold", o.local_threshold);
    r.read("local_threshold_growth", o.local_threshold_growth);
    r.read("reference_blend", o.reference_blend);
    r.read("ambiguity_ratio", o.ambiguity_ratio);
    r.read("histogram_bins", o.histogram_bins);
    r.read("histogram_smoothing", o.histogram_smoothing);
    r.read("global_threshold", o.global_threshold);
    r.read("global_veto", o.global_veto);
    r.read("model_radius", o.model_radius);
    r.read("max_iterations", o.max_iterations);
    r.read("stop_fraction", o.stop_fraction);
    r.read("final_edge_weight", o.final_edge_weight);
    r.read("final_global_weight", o.final_global_weight);
    r.read("smoothing_radius", o.smoothing_radius);
    r.read("hole_fill_fraction", o.hole_fill_fraction);
    r.read("cut_border_fraction", o.cut_border_fraction);
    std::string band = to_string(o.matting_band);
    r.read<std::string>(
        "matting_band", band,
        [](const std::string& b) { return b == "mixing" || b == "stop_states"; },
        "\"mixing\" or \"stop_states\"");
    o.matting_band = perception::matting_band_from_string(band);
    r.read("matting_mixing_ratio", o.matting_mixing_ratio);
    r.read("matting_mixing_min_distance", o.matting_mixing_min_distance);
    r.read("matting_probe_radius", o.matting_probe_radius);
    r.read("matting_band_dilation", o.matting_band_dilation);
    r.read("matting_samples", o.matting_samples);
    r.read("matting_search_radius", o.matting_search_radius);
    r.read("matting_refine_radius", o.matting_refine_radius);
    r.read("matting_refine_eps", o.matting_refine_eps);
    r.finish();
    try {
      perception::validate_options(o);
    } catch (const std::invalid_argument& e) {
      // "segment: options.<field> must be ..." → the params.json path of the field.
      const std::string what = e.what();
      const auto start = what.find("options.");
      const auto end = what.find(' ', start);
      const std::string field =
          start == std::string::npos ? "" : what.substr(start + 8, end - start - 8);
      throw ParamError(name() + "." + field, what.substr(end == std::string::npos ? 0 : end + 1));
    }
    options_ = o;
    return r.resolved();
  }

  [[nodiscard]] bool applicable(const JobDirectory& dir, std::string& reason) const override {
    if (!dir.has("view.png")) {
      reason = "no view.png (the rectify stage did not run)";
      return false;
    }
    if (!dir.has("trimap.png")) {
      reason = "no trimap.png (the trimap stage did not run)";
      return false;
    }
    return true;
  }

  void run(StageContext& ctx) override {
    const cv::Mat view = ctx.dir().read_image("view.png");
    const cv::Mat trimap = ctx.dir().read_image("trimap.png");
    if (view.type() != CV_8UC3) throw StageError(name(), "view.png must be an 8-bit colour image");
    if (trimap.type() != CV_8UC1) {
      throw StageError(name(), "trimap.png must be an 8-bit single-channel image");
    }
    ctx.progress(0.1, "segmenting");
    perception::SegmentationResult r;
    try {
      r = perception::segment(view, trimap, options_);
    } catch (const std::invalid_argument& e) {
      throw StageError(name(), e.what());
    }
    ctx.progress(0.9, "writing artifacts");
    ctx.write_image("mask.png", r.mask);
    ctx.write_image("alpha.png", r.alpha);
    ctx.write_image("state.png", perception::visualize_states(r.state, r.mask));
    auto& m = ctx.metrics();
    m["mode"] = to_string(options_.mode);
    m["iterations"] = r.iterations;
    m["unknown_pixels"] = r.unknown_pixels;
    m["resolved_pixels"] = r.resolved_pixels;
    m["foreground_share"] =
        static_cast<double>(cv::countNonZero(r.mask)) / static_cast<double>(r.mask.total());
  }

 private:
  perception::SegmentationOptions options_;
};

}  // namespace

std::unique_ptr<Stage> make_segment_stage() {
  return std::make_unique<SegmentStage>();
}

}  // namespace easel::pipeline::stages
