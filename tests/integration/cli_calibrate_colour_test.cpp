// `easel calibrate colour` end to end: a synthetic photo of a cast chart in, a model file out, the
// ΔE figures printed; and the errors for a photo without a chart.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "cli_support.hpp"
#include "easel/perception/colour_calibration.hpp"
#include "easel/testing/colour_cast.hpp"

namespace easel {
namespace {

using ::testing::HasSubstr;
using testing::cli::run_cli;

TEST(CliCalibrateColour, AChartPhotoGivesAModelAndTheFigures) {
  testing::ScratchDir scratch("easel-cli-colour");
  const std::array<cv::Point2f, 4> corners{{{330, 260}, {1000, 300}, {960, 740}, {300, 700}}};
  const cv::Mat photo = testing::photograph(perception::draw_colour_chart(80), {1280, 960}, corners,
                                            testing::cool_cast(), 1.2, 2.0, 9);
  ASSERT_TRUE(cv::imwrite((scratch / "chart.png").string(), photo));
  const auto out = scratch / "colour.yml";
  const auto r = run_cli("calibrate colour --image " + (scratch / "chart.png").string() +
                         " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("delta E2000 before: mean "));
  EXPECT_THAT(r.output, HasSubstr("delta E2000 after:  mean "));
  const auto model = perception::read_colour_calibration(out);
  EXPECT_LT(model.after.mean, 3.0);
  EXPECT_GT(model.before.mean, 8.0);

  // From a camera: a directory camera stands in for the device.
  std::filesystem::create_directories(scratch / "frames");
  ASSERT_TRUE(cv::imwrite((scratch / "frames" / "0.png").string(), photo));
  const auto cam =
      run_cli("calibrate colour --camera dir:" + (scratch / "frames").string() + " --save " +
              (scratch / "taken.png").string() + " --out " + (scratch / "cam.yml").string());
  ASSERT_EQ(cam.exit_code, 0) << cam.output;
  EXPECT_TRUE(std::filesystem::exists(scratch / "taken.png"));
  EXPECT_NEAR(perception::read_colour_calibration(scratch / "cam.yml").after.mean, model.after.mean,
              1e-9);
}

TEST(CliCalibrateColour, APhotoWithoutAChartIsAnError) {
  testing::ScratchDir scratch("easel-cli-colour");
  ASSERT_TRUE(cv::imwrite((scratch / "grey.png").string(),
                          cv::Mat(600, 800, CV_8UC3, cv::Scalar(120, 130, 140))));
  const auto r = run_cli("calibrate colour --image " + (scratch / "grey.png").string() + " --out " +
                         (scratch / "c.yml").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("no 24-patch ColorChecker"));
  EXPECT_FALSE(std::filesystem::exists(scratch / "c.yml"));
  const auto missing = run_cli("calibrate colour --out " + (scratch / "c.yml").string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.output, HasSubstr("--image or --camera"));
  // The stereo calibration still wants its --out.
  const auto stereo = run_cli("calibrate --left 'x*.png' --right 'y*.png'");
  EXPECT_EQ(stereo.exit_code, 2);
  EXPECT_THAT(stereo.output, HasSubstr("--out is required"));
}

}  // namespace
}  // namespace easel
