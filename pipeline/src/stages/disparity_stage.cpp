// Stage "disparity": SGBM (or BM) disparity of the rectified pair and, when given, of the empty
// scene. disparity_raw.png and background_disparity_raw.png are 16-bit, value = 16 · disparity, 0 =
// invalid; disparity.png is the colourised view. A scene whose disparity is missing over more than
// warn_invalid_fraction of the picture gets a warning (log event and the stage's metrics) saying
// what to try.

#include <opencv2/core.hpp>

#include "easel/perception/disparity.hpp"
#include "easel/pipeline/errors.hpp"
#include "easel/pipeline/params.hpp"
#include "stages.hpp"
#include "stereo_artifacts.hpp"

namespace easel::pipeline::stages {
namespace {

namespace a = artifacts;

// The bundled sample misses 20 % (occlusions, the strip left of the search range); 35 % is well
// past what a good pair loses.
constexpr double kWarnInvalidFraction = 0.35;

std::string percent(double fraction) {
  return std::to_string(static_cast<int>(fraction * 100.0 + 0.5)) + " %";
}

// Why so much may be missing, from where the valid disparities lie in the searched range: piled up
// at its top, the scene comes nearer than the range reaches.
std::string invalid_share_warning(const perception::DisparityMap& scene,
                                  const perception::DisparityOptions& o, double invalid) {
  const int valid = cv::countNonZero(scene.valid);
  const double top = o.min_disparity + 0.9 * o.num_disparities;
  const int near_top = valid == 0 ? 0 : cv::countNonZero((scene.disparity >= top) & scene.valid);
  std::string w = "the disparity is missing on " + percent(invalid) + " of the picture";
  if (valid > 0 && near_top > valid / 20) {
    return w + "; " + percent(static_cast<double>(near_top) / valid) +
           " of what was found lies at the top of the searched range: the scene may come nearer "
           "than it reaches, try a larger num_disparities (now " +
           std::to_string(o.num_disparities) + ")";
  }
  return w +
         ": the pair may lack texture, be out of focus or not rectified (see view.png and "
         "rectified_right.png), or lie beyond min_disparity + num_disparities (" +
         std::to_string(o.min_disparity) + " + " + std::to_string(o.num_disparities) + ")";
}

class DisparityStage final : public Stage {
 public:
  [[nodiscard]] std::string name() const override { return "disparity"; }

  nlohmann::json configure(const nlohmann::json& section) override {
    ParamReader r(section, name());
    perception::DisparityOptions o;
    std::string matcher = perception::to_string(o.matcher);
    const auto non_negative = [](const int& v) { return v >= 0; };
    r.read<std::string>(
        "matcher", matcher,
        [](const std::string& m) {
          return m == "sgbm_3way" || m == "sgbm" || m == "sgbm_hh" || m == "bm";
        },
        "one of sgbm_3way, sgbm, sgbm_hh, bm");
    o.matcher = perception::parse_stereo_matcher(matcher);
    r.read<int>("min_disparity", o.min_disparity, non_negative, ">= 0");
    r.read<int>(
        "num_disparities", o.num_disparities,
        [](const int& v) { return v > 0 && v % 16 == 0 && v <= 1024; },
        "a positive multiple of 16, at most 1024");
    r.read<int>(
        "block_size", o.block_size, [](const int& v) { return v >= 1 && v % 2 == 1 && v <= 255; },
        "odd, in [1, 255]");
    r.read<int>("p1", o.p1, non_negative, ">= 0 (0 = 8 · channels · block_size²)");
    r.read<int>("p2", o.p2, non_negative, ">= 0 (0 = 32 · channels · block_size²)");
    r.read<int>(
        "uniqueness_ratio", o.uniqueness_ratio, [](const int& v) { return v >= 0 && v <= 100; },
        "in [0, 100]");
    r.read<int>("speckle_window_size", o.speckle_window_size, non_negative, ">= 0");
    r.read<int>("speckle_range", o.speckle_range, non_negative, ">= 0");
    r.read<int>("disp12_max_diff", o.disp12_max_diff);
    r.read<int>(
        "pre_filter_cap", o.pre_filter_cap, [](const int& v) { return v >= 1 && v <= 63; },
        "in [1, 63]");
    double warn = kWarnInvalidFraction;
    r.read<double>(
        "warn_invalid_fraction", warn, [](const double& v) { return v > 0.0 && v <= 1.0; },
        "in (0, 1]");
    r.finish();
    try {
      perception::validate(o);  // cross-field rules (e.g. BM needs block_size >= 5)
    } catch (const std::invalid_argument& e) {
      throw ParamError(name(), e.what());
    }
    options_ = o;
    warn_invalid_fraction_ = warn;
    return r.resolved();
  }

  // SGBM leaves the first min_disparity + num_disparities columns without a match: the pair must
  // be wider than that, with a block's width to spare.
  void check_image_size(int width, int height) const override {
    const int needed = options_.min_disparity + options_.num_disparities + options_.block_size;
    if (width <= needed || height < options_.block_size) {
      throw InputError("left", "the stereo pair is " + std::to_string(width) + "x" +
                                   std::to_string(height) +
                                   ": the disparity search needs it wider than min_disparity + "
                                   "num_disparities + block_size (" +
                                   std::to_string(options_.min_disparity) + " + " +
                                   std::to_string(options_.num_disparities) + " + " +
                                   std::to_string(options_.block_size) + ")");
    }
  }

  void run(StageContext& ctx) override {
    auto& dir = ctx.dir();
    const auto scene = perception::compute_disparity(dir.read_image(a::kView),
                                                     dir.read_image(a::kRectifiedRight), options_);
    const cv::Mat raw = perception::encode_disparity_16u(scene);
    // A textureless pair "matches" everywhere at disparity 0 (infinitely far), which carries no
    // depth either; the 16-bit encoding drops it, so this counts what later stages can use.
    if (cv::countNonZero(raw) == 0) {
      throw std::runtime_error(
          "the disparity is invalid everywhere (or zero, i.e. infinitely far): the pair may be "
          "textureless, not rectified, or its disparities lie outside [min_disparity, "
          "min_disparity "
          "+ num_disparities)");
    }
    ctx.write_image(a::kDisparity, perception::colourize_disparity(
                                       scene, static_cast<float>(options_.min_disparity +
                                                                 options_.num_disparities)));
    ctx.write_image(a::kDisparityRaw, raw);
    const double invalid = scene.invalid_fraction();
    ctx.metrics()["invalid_fraction"] = invalid;
    if (invalid > warn_invalid_fraction_) {
      const std::string warning = invalid_share_warning(scene, options_, invalid);
      ctx.log(LogLevel::warning, warning);
      ctx.metrics()["warning"] = warning;
    }
    if (dir.has(a::kBackgroundView) && dir.has(a::kBackgroundRectifiedRight)) {
      const auto empty =
          perception::compute_disparity(dir.read_image(a::kBackgroundView),
                                        dir.read_image(a::kBackgroundRectifiedRight), options_);
      ctx.write_image(a::kBackgroundDisparityRaw, perception::encode_disparity_16u(empty));
      ctx.metrics()["background_invalid_fraction"] = empty.invalid_fraction();
    }
  }

 private:
  perception::DisparityOptions options_;
  double warn_invalid_fraction_ = kWarnInvalidFraction;
};

}  // namespace

std::unique_ptr<Stage> make_disparity_stage() {
  return std::make_unique<DisparityStage>();
}

}  // namespace easel::pipeline::stages
