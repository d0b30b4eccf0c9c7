// Stage "disparity": SGBM (or BM) disparity of the rectified pair and, when given, of the empty
// scene. disparity_raw.png and background_disparity_raw.png are 16-bit, value = 16 · disparity, 0 =
// invalid; disparity.png is the colourised view.

#include "easel/perception/disparity.hpp"
#include "easel/pipeline/params.hpp"
#include "stages.hpp"
#include "stereo_artifacts.hpp"

namespace easel::pipeline::stages {
namespace {

namespace a = artifacts;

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
    r.finish();
    try {
      perception::validate(o);  // cross-field rules (e.g. BM needs block_size >= 5)
    } catch (const std::invalid_argument& e) {
      throw ParamError(name(), e.what());
    }
    options_ = o;
    return r.resolved();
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
    ctx.metrics()["invalid_fraction"] = scene.invalid_fraction();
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
};

}  // namespace

std::unique_ptr<Stage> make_disparity_stage() {
  return std::make_unique<DisparityStage>();
}

}  // namespace easel::pipeline::stages
