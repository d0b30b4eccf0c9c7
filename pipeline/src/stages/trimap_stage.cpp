// Stage "trimap": the automatic marking (sure FG / unknown / sure BG) from the rough mask (or the
// person's mask), the empty scene's view for the band pixels that still show the background
// unchanged, and then the person's guidance (box, scribbles, trimap: perception/guidance.hpp).
// Not applicable with neither a rough mask nor guidance: a trimap invented from nothing would
// mislead the segmentation.

#include "easel/perception/guidance.hpp"
#include "easel/perception/trimap.hpp"
#include "easel/pipeline/errors.hpp"
#include "easel/pipeline/params.hpp"
#include "stages.hpp"
#include "stereo_artifacts.hpp"

namespace easel::pipeline::stages {
namespace {

namespace a = artifacts;

class TrimapStage final : public Stage {
 public:
  [[nodiscard]] std::string name() const override { return "trimap"; }
  [[nodiscard]] bool reads_guidance() const override { return true; }

  nlohmann::json configure(const nlohmann::json& section) override {
    ParamReader r(section, name());
    perception::TrimapOptions o;
    const auto count = [](const int& v) { return v >= -1 && v <= 1000; };
    r.read<int>("erosions", o.erosions, count, "in [0, 1000], or -1 for scaled to the image");
    r.read<int>("dilations", o.dilations, count, "in [0, 1000], or -1 for scaled to the image");
    const auto fraction = [](const double& v) { return v > 0.0 && v < 0.5; };
    r.read<double>("erosion_fraction", o.erosion_fraction, fraction, "in (0, 0.5)");
    r.read<double>("dilation_fraction", o.dilation_fraction, fraction, "in (0, 0.5)");
    r.read<double>(
        "unchanged_delta_e", o.unchanged_delta_e,
        [](const double& v) { return v >= 0.0 && v <= 100.0; }, "in [0, 100] (0 = off)");
    r.read<int>(
        "unchanged_erosions", o.unchanged_erosions, [](const int& v) { return v >= 0 && v <= 50; },
        "in [0, 50]");
    r.read<int>("unchanged_margin", o.unchanged_margin, count,
                "in [0, 1000], or -1 for a third of the erosion count");
    r.read<int>(
        "unchanged_window", o.unchanged_window,
        [](const int& v) { return v >= 3 && v <= 31 && v % 2 == 1; }, "odd, in [3, 31]");
    r.read<double>(
        "unchanged_min_correlation", o.unchanged_min_correlation,
        [](const double& v) { return v > 0.0 && v < 1.0; }, "in (0, 1)");
    r.read<double>(
        "unchanged_min_texture", o.unchanged_min_texture,
        [](const double& v) { return v >= 0.0 && v <= 100.0; }, "in [0, 100]");
    r.read<double>(
        "changed_delta_e", o.changed_delta_e,
        [](const double& v) { return v >= 0.0 && v <= 100.0; }, "in [0, 100] (0 = off)");
    r.finish();
    options_ = o;
    return r.resolved();
  }

  [[nodiscard]] bool applicable(const JobDirectory& dir, std::string& reason) const override {
    if (dir.has(a::kRoughMask) || has_guidance(dir)) {
      return true;
    }
    reason =
        "no rough_mask.png and no guidance: the background stage did not run, so there is no "
        "automatic marking to erode and dilate";
    return false;
  }

  void run(StageContext& ctx) override {
    auto& dir = ctx.dir();
    const bool user_mask = dir.has(a::kGuidanceMask);
    const cv::Mat rough = user_mask                ? dir.read_image(a::kGuidanceMask)
                          : dir.has(a::kRoughMask) ? dir.read_image(a::kRoughMask)
                                                   : cv::Mat();
    auto& m = ctx.metrics();
    m["rough_mask"] = user_mask ? "guidance_mask.png" : rough.empty() ? "none" : "rough_mask.png";
    cv::Mat labels;
    // A rough mask that found nothing leaves the guidance alone to mark the object.
    if (!rough.empty() && (cv::countNonZero(rough) > 0 || !has_guidance(dir))) {
      labels = automatic_trimap(dir, rough, !user_mask, m);
    }
    if (has_guidance(dir)) {
      labels = apply_guidance(dir, labels, m);
    }
    ctx.write_image(a::kTrimap, labels);
    m["sure_foreground_share"] = share(labels, perception::kTrimapForeground);
    m["unknown_share"] = share(labels, perception::kTrimapUnknown);
    m["sure_background_share"] = share(labels, perception::kTrimapBackground);
  }

 private:
  static bool has_guidance(const JobDirectory& dir) {
    return dir.has(a::kGuidanceBox) || dir.has(a::kGuidanceScribbles) ||
           dir.has(a::kGuidanceTrimap) || dir.has(a::kGuidanceMask);
  }

  static double share(const cv::Mat& labels, unsigned char value) {
    return static_cast<double>(cv::countNonZero(labels == value)) /
           static_cast<double>(labels.total());
  }

  // The person's box, scribbles and trimap over the automatic trimap (empty when there is none).
  cv::Mat apply_guidance(const JobDirectory& dir, const cv::Mat& automatic, nlohmann::json& m) {
    perception::Guidance g;
    nlohmann::json used = nlohmann::json::array();
    if (dir.has(a::kGuidanceBox)) {
      const auto box = dir.read_json(a::kGuidanceBox).at("box").get<std::vector<int>>();
      g.box = cv::Rect(box.at(0), box.at(1), box.at(2), box.at(3));
      used.push_back("box");
    }
    if (dir.has(a::kGuidanceScribbles)) {
      g.scribbles = dir.read_image(a::kGuidanceScribbles);
      used.push_back("scribbles");
    }
    if (dir.has(a::kGuidanceTrimap)) {
      g.trimap = dir.read_image(a::kGuidanceTrimap);
      used.push_back("trimap");
    }
    if (dir.has(a::kGuidanceMask)) {
      used.push_back("mask");
    }
    m["guidance"] = used;
    if (g.empty()) {
      return automatic;
    }
    try {
      return perception::guided_trimap(dir.read_image(a::kView), automatic, g, guidance_);
    } catch (const std::invalid_argument& e) {
      throw StageError(name(), e.what());
    }
  }

  cv::Mat automatic_trimap(const JobDirectory& dir, const cv::Mat& rough, bool with_evidence,
                           nlohmann::json& m) {
    perception::EmptySceneEvidence evidence;
    // A job directory from before background_depth.png existed resumes without the rule; the
    // person's own mask is not what the empty scene was compared with.
    if (with_evidence && (options_.unchanged_delta_e > 0.0 || options_.changed_delta_e > 0.0) &&
        dir.has(a::kView) && dir.has(a::kBackgroundView) && dir.has(a::kBackgroundDepth)) {
      evidence.scene_bgr = dir.read_image(a::kView);
      evidence.background_bgr = dir.read_image(a::kBackgroundView);
      evidence.background_depth = dir.read_image(a::kBackgroundDepth);
      if (dir.has(a::kForegroundDepth)) {
        evidence.foreground_depth = dir.read_image(a::kForegroundDepth);
      }
    }
    const auto trimap = perception::make_trimap(rough, options_, evidence);
    m["erosions"] = trimap.erosions;
    m["dilations"] = trimap.dilations;
    m["unchanged_pixels"] = trimap.unchanged_pixels;
    m["changed_pixels"] = trimap.changed_pixels;
    // A job directory from before foreground_depth.png existed, or no empty scene: say whether
    // the mirror rule ran, so that 0 changed pixels is not mistaken for "nothing qualified".
    m["changed_rule_applied"] =
        options_.changed_delta_e > 0.0 && !evidence.foreground_depth.empty();
    return trimap.labels;
  }

  perception::TrimapOptions options_;
  perception::GuidanceOptions guidance_;
};

}  // namespace

std::unique_ptr<Stage> make_trimap_stage() {
  return std::make_unique<TrimapStage>();
}

}  // namespace easel::pipeline::stages
