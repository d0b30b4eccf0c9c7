// Stage "rectify": puts the stereo pair (and the empty-scene pair) into rectified geometry when a
// calibration is given. Without one the images are taken as already rectified and copied, so
// view.png is always the left image in the geometry of every later mask.

#include "easel/perception/stereo_calibration.hpp"
#include "easel/pipeline/params.hpp"
#include "stages.hpp"
#include "stereo_artifacts.hpp"

namespace easel::pipeline::stages {
namespace {

namespace a = artifacts;

class RectifyStage final : public Stage {
 public:
  [[nodiscard]] std::string name() const override { return "rectify"; }

  nlohmann::json configure(const nlohmann::json& section) override {
    ParamReader r(section, name());
    r.finish();
    return r.resolved();
  }

  void run(StageContext& ctx) override {
    auto& dir = ctx.dir();
    const cv::Mat left = dir.read_image(a::kLeft);
    const cv::Mat right = dir.read_image(a::kRight);
    const bool has_background = dir.has(a::kBackgroundLeft) && dir.has(a::kBackgroundRight);
    if (!dir.has(a::kCalibration)) {
      ctx.log(LogLevel::info, "rectify: no calibration given; the pair is taken as rectified");
      ctx.write_image(a::kView, left);
      ctx.write_image(a::kRectifiedRight, right);
      if (has_background) {
        ctx.write_image(a::kBackgroundView, dir.read_image(a::kBackgroundLeft));
        ctx.write_image(a::kBackgroundRectifiedRight, dir.read_image(a::kBackgroundRight));
      }
      ctx.metrics()["rectified"] = false;
      return;
    }
    const auto calibration = perception::parse_stereo_calibration(dir.read_text(a::kCalibration));
    perception::require_image_size(calibration, left.size(), "left");
    const auto maps = perception::make_rectification_maps(calibration);
    const auto pair = perception::rectify_pair(left, right, maps);
    ctx.write_image(a::kView, pair.left);
    ctx.write_image(a::kRectifiedRight, pair.right);
    if (has_background) {
      const auto empty = perception::rectify_pair(dir.read_image(a::kBackgroundLeft),
                                                  dir.read_image(a::kBackgroundRight), maps);
      ctx.write_image(a::kBackgroundView, empty.left);
      ctx.write_image(a::kBackgroundRectifiedRight, empty.right);
    }
    ctx.metrics()["rectified"] = true;
    ctx.metrics()["rectified_focal_length_px"] = calibration.rectified_focal_length();
    ctx.metrics()["baseline"] = calibration.baseline();
  }
};

}  // namespace

std::unique_ptr<Stage> make_rectify_stage() {
  return std::make_unique<RectifyStage>();
}

}  // namespace easel::pipeline::stages
