#include "easel/perception/colour_calibration.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <iostream>
#include <opencv2/imgproc.hpp>

#include "easel/perception/colour_space.hpp"
#include "easel/testing/colour_cast.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::perception {
namespace {

using easel::testing::ColourCast;
using ::testing::HasSubstr;

// An oblique view of the chart filling about a third of a 1280×960 frame.
const std::array<cv::Point2f, 4> kOblique{{{330, 260}, {1000, 300}, {960, 740}, {300, 700}}};

cv::Mat chart_photo(const ColourCast& cast, unsigned seed,
                    const std::array<cv::Point2f, 4>& corners = kOblique) {
  return testing::photograph(draw_colour_chart(80), {1280, 960}, corners, cast, 1.2, 2.0, seed);
}

// Each cast's chart is detected and fitted once for the whole suite (a fit takes about a second).
const ColourCalibration& warm_calibration() {
  static const ColourCalibration c = calibrate_colour(chart_photo(testing::warm_cast(), 2));
  return c;
}
const ColourCalibration& cool_calibration() {
  static const ColourCalibration c = calibrate_colour(chart_photo(testing::cool_cast(), 3));
  return c;
}

// Mean CIEDE2000 between two 8-bit BGR images.
double mean_delta_e(const cv::Mat& a, const cv::Mat& b) {
  double sum = 0.0;
  for (int r = 0; r < a.rows; ++r) {
    for (int c = 0; c < a.cols; ++c) {
      const cv::Vec3b p = a.at<cv::Vec3b>(r, c);
      const cv::Vec3b q = b.at<cv::Vec3b>(r, c);
      sum += delta_e2000(srgb_to_lab({p[2], p[1], p[0]}), srgb_to_lab({q[2], q[1], q[0]}));
    }
  }
  return sum / static_cast<double>(a.total());
}

TEST(ColourCalibration, AnUncastChartMeasuresAsItsReference) {
  const ColourCalibration c = calibrate_colour(chart_photo(ColourCast{.gamma = 2.4}, 1), {}, {});
  // gamma 2.4 on linear sRGB is close to sRGB itself: only the drawing's rounding, blur and noise.
  EXPECT_LT(c.before.mean, 3.0);
  EXPECT_LT(c.after.mean, 1.5);
}

// The bound: a mean CIEDE2000 of 3 is about where a side-by-side difference becomes easy to see;
// the casts below start at 10-20 and an exact model of them is outside the fitted family (their
// crosstalk acts before the tone curve, the model's after its own gamma), so reaching 3 means the
// fit removed nearly all of the cast rather than memorising one camera.
TEST(ColourCalibration, AWarmCastWithAnotherToneCurveIsCorrected) {
  const ColourCalibration& c = warm_calibration();
  std::cout << "warm cast: delta E2000 before " << c.before.mean << " (max " << c.before.max
            << "), after " << c.after.mean << " (max " << c.after.max << "), gamma "
            << c.model.gamma << "\n";
  EXPECT_GT(c.before.mean, 8.0);
  EXPECT_LT(c.after.mean, 3.0);
  EXPECT_LT(c.after.max, 8.0);
  EXPECT_LT(c.after.mean, c.before.mean / 3.0);
}

TEST(ColourCalibration, AHeldOutCoolCastWithFlareIsCorrected) {
  const ColourCalibration& c = cool_calibration();
  std::cout << "cool cast: delta E2000 before " << c.before.mean << " (max " << c.before.max
            << "), after " << c.after.mean << " (max " << c.after.max << "), gamma "
            << c.model.gamma << "\n";
  EXPECT_GT(c.before.mean, 8.0);
  EXPECT_LT(c.after.mean, 3.0);
  EXPECT_LT(c.after.max, 8.0);
}

// Casts drawn at random (seeded) from a wide family, so the bound is not met for two chosen casts
// only: crosstalk up to 0.2 per channel pair, gains 0.6-1.3, tone curves 1.7-2.8, flare to 2 %.
TEST(ColourCalibration, RandomCastsAreCorrected) {
  cv::RNG rng(2026);
  for (int trial = 0; trial < 3; ++trial) {
    ColourCast cast;
    for (int r = 0; r < 3; ++r) {
      double off = 0.0;
      for (int c = 0; c < 3; ++c) {
        if (r == c) continue;
        cast.mix(r, c) = rng.uniform(0.0, 0.2);
        off += cast.mix(r, c);
      }
      cast.mix(r, r) = 1.0 - off;
      cast.gain[r] = rng.uniform(0.6, 1.3);
    }
    cast.gamma = rng.uniform(1.7, 2.8);
    cast.flare = rng.uniform(0.0, 0.02);
    const ColourCalibration c = calibrate_colour(chart_photo(cast, 100 + trial));
    std::cout << "random cast " << trial << ": gamma " << cast.gamma << ", delta E2000 before "
              << c.before.mean << " (max " << c.before.max << "), after " << c.after.mean
              << " (max " << c.after.max << ")\n";
    EXPECT_LT(c.after.mean, 3.0) << "trial " << trial;
    EXPECT_LT(c.after.mean, c.before.mean) << "trial " << trial;
  }
}

TEST(ColourCalibration, TheModelCorrectsColoursThatAreNotOnTheChart) {
  const ColourCast cast = testing::cool_cast();
  const ColourCalibration& c = cool_calibration();
  // Random colours, never seen by the fit.
  cv::Mat scene(64, 64, CV_8UC3);
  cv::RNG rng(11);
  rng.fill(scene, cv::RNG::UNIFORM, 30, 230);
  const cv::Mat photo = testing::apply_cast(scene, cast);
  const double before = mean_delta_e(photo, scene);
  const double after = mean_delta_e(apply_colour_model(photo, c.model), scene);
  std::cout << "random colours under the cool cast: delta E2000 " << before << " -> " << after
            << "\n";
  EXPECT_GT(before, 8.0);
  EXPECT_LT(after, 4.0);
}

TEST(ColourCalibration, ImageAndSingleColourApplyAgree) {
  const ColourCalibration& c = warm_calibration();
  cv::Mat img(16, 16, CV_8UC3);
  cv::RNG rng(3);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  const cv::Mat out = apply_colour_model(img, c.model);
  for (int r = 0; r < img.rows; ++r) {
    for (int k = 0; k < img.cols; ++k) {
      const cv::Vec3b p = img.at<cv::Vec3b>(r, k);
      const cv::Vec3d v = apply_colour_model(cv::Vec3d(p[0], p[1], p[2]), c.model);
      for (int ch = 0; ch < 3; ++ch)
        EXPECT_NEAR(out.at<cv::Vec3b>(r, k)[ch], std::clamp(v[ch], 0.0, 255.0), 1.0);
    }
  }
}

TEST(ColourCalibration, NoChartIsSaidSo) {
  const cv::Mat blank(960, 1280, CV_8UC3, cv::Scalar(120, 130, 140));
  try {
    (void)calibrate_colour(blank);
    FAIL() << "no exception";
  } catch (const ColourChartNotFound& e) {
    EXPECT_THAT(e.what(), HasSubstr("no 24-patch ColorChecker"));
  }
}

TEST(ColourCalibration, AChartCutByTheFrameIsRefused) {
  // The chart's left column runs off the picture.
  const std::array<cv::Point2f, 4> cut{{{-60, 260}, {640, 260}, {640, 720}, {-60, 720}}};
  try {
    (void)calibrate_colour(chart_photo(testing::warm_cast(), 6, cut));
    FAIL() << "no exception";
  } catch (const ColourChartNotFound& e) {
    // mcc still finds the chart and places its grid partly outside the picture.
    EXPECT_THAT(e.what(), HasSubstr("partly out of frame"));
  }
}

TEST(ColourCalibration, BadInputsNameTheField) {
  EXPECT_THROW((void)calibrate_colour(cv::Mat()), std::invalid_argument);
  EXPECT_THROW((void)calibrate_colour(cv::Mat(10, 10, CV_8UC1)), std::invalid_argument);
  std::array<cv::Vec3d, 24> nan{};
  nan[3] = cv::Vec3d(std::nan(""), 0, 0);
  EXPECT_THROW((void)fit_colour_model(nan), std::invalid_argument);
  std::array<cv::Vec3d, 24> ok{};
  EXPECT_THROW((void)fit_colour_model(ok, {.gamma_step = 0.0}), std::invalid_argument);
  ColourModel m;
  m.gamma = 0.0;
  EXPECT_THROW((void)apply_colour_model(cv::Mat(4, 4, CV_8UC3), m), std::invalid_argument);
}

TEST(ColourCalibration, SavedModelsReadBackAndBadFilesAreRefused) {
  const ColourCalibration& c = warm_calibration();
  const easel::testing::ScratchDir dir;
  const auto path = dir.path() / "colour.yml";
  write_colour_calibration(path, c);
  const ColourCalibration back = read_colour_calibration(path);
  EXPECT_DOUBLE_EQ(back.model.gamma, c.model.gamma);
  for (int i = 0; i < 12; ++i)
    EXPECT_NEAR(back.model.matrix.val[i], c.model.matrix.val[i], 1e-9);
  EXPECT_NEAR(back.after.mean, c.after.mean, 1e-9);

  const auto message = [](const std::string& text) {
    try {
      (void)parse_colour_calibration(text);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_THAT(message("not yaml at all {"), HasSubstr("colour calibration"));
  EXPECT_THAT(message("%YAML:1.0\n---\nkind: other\n"), HasSubstr("'kind'"));
  EXPECT_THAT(message("%YAML:1.0\n---\nkind: easel-colour-model\nversion: 1\ngamma: 2.0\n"),
              HasSubstr("'matrix'"));
  EXPECT_THAT(message("%YAML:1.0\n---\nkind: easel-colour-model\nversion: 1\ngamma: 9.0\n"
                      "matrix: !!opencv-matrix\n   rows: 4\n   cols: 3\n   dt: d\n"
                      "   data: [1,0,0,0,1,0,0,0,1,0,0,0]\n"),
              HasSubstr("gamma"));
  EXPECT_THAT(message("%YAML:1.0\n---\nkind: x\n---\n-"), HasSubstr("colour calibration"));
  EXPECT_THROW((void)read_colour_calibration(dir.path() / "missing.yml"), std::invalid_argument);
}

}  // namespace
}  // namespace easel::perception
