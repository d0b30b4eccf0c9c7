#include "easel/composite/stereo_composite.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "easel/testing/test_support.hpp"

namespace easel::composite {
namespace {

cv::Mat texture(cv::Size size, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat t(size, CV_8UC3);
  rng.fill(t, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(256));
  cv::GaussianBlur(t, t, {0, 0}, 0.8);
  return t;
}

struct Fixture {
  cv::Mat background_left, background_right, object, mask;
};

Fixture fixture() {
  Fixture f;
  const cv::Mat wall = texture({400, 200}, 3U);
  f.background_left = wall(cv::Rect(0, 0, 300, 200)).clone();
  f.background_right = wall(cv::Rect(5, 0, 300, 200)).clone();  // a wall at disparity 5
  f.object = texture({120, 90}, 4U);
  f.mask = cv::Mat::zeros(90, 120, CV_8U);
  cv::ellipse(f.mask, {60, 45}, {50, 35}, 0, 0, 360, cv::Scalar(255), cv::FILLED);
  cv::ellipse(f.mask, {60, 45}, {50, 35}, 0, 0, 360, cv::Scalar(128), 2);
  return f;
}

TEST(StereoComposite, ObjectIsPastedNearerWithExactTruth) {
  const Fixture f = fixture();
  CompositeOptions o;
  o.noise_sigma = 0.0;
  o.matcher.num_disparities = 32;
  cv::RNG rng(1);
  const auto c =
      make_stereo_composite(f.object, f.mask, f.background_left, f.background_right, o, rng);
  EXPECT_NEAR(c.background_max_disparity, 5.F, 0.5F);
  EXPECT_GE(c.object_disparity, 5 + o.min_gap);
  EXPECT_LE(c.object_disparity, 6 + o.max_gap);
  ASSERT_EQ(c.truth.size(), f.background_left.size());
  EXPECT_GT(cv::countNonZero(c.truth == 255), 1000);
  EXPECT_GT(cv::countNonZero(c.truth == kTruthMixed), 0);
  EXPECT_EQ(cv::countNonZero(c.truth(cv::Rect(0, 0, c.placement.x, 200))), 0) << "outside the box";
  // Where the truth says object, the right view shows the same pixel object_disparity to the left.
  int checked = 0;
  for (int y = 0; y < c.truth.rows; ++y) {
    for (int x = 0; x < c.truth.cols; ++x) {
      if (c.truth.at<unsigned char>(y, x) != 255) continue;
      // Nearly opaque (alpha >= 0.95) pixels blend in at most 5 % of the backgrounds, which differ.
      const cv::Vec3i l = c.left.at<cv::Vec3b>(y, x);
      const cv::Vec3i r = c.right.at<cv::Vec3b>(y, x - c.object_disparity);
      ASSERT_LE(cv::norm(l - r, cv::NORM_INF), 13.0) << "at " << x << "," << y;
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
  // Outside the object's box the scene is the empty scene (no noise here).
  cv::Mat outside(c.truth.size(), CV_8U, cv::Scalar(255));
  outside(c.placement).setTo(0);
  cv::Mat diff;
  cv::absdiff(c.left, c.background_left, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(cv::countNonZero(diff & outside), 0);
}

TEST(StereoComposite, NoiseMakesTheEmptySceneDifferAndTheSeedReproduces) {
  const Fixture f = fixture();
  CompositeOptions o;
  o.background_max_disparity = 5.F;
  cv::RNG a(9), b(9);
  const auto c1 =
      make_stereo_composite(f.object, f.mask, f.background_left, f.background_right, o, a);
  const auto c2 =
      make_stereo_composite(f.object, f.mask, f.background_left, f.background_right, o, b);
  EXPECT_EQ(cv::norm(c1.left, c2.left, cv::NORM_INF), 0.0);
  EXPECT_EQ(c1.placement, c2.placement);
  EXPECT_GT(cv::norm(c1.background_left, f.background_left, cv::NORM_L1), 0.0);
  EXPECT_LT(cv::norm(c1.background_left, f.background_left, cv::NORM_L2) /
                std::sqrt(static_cast<double>(f.background_left.total() * 3)),
            3.0);
}

TEST(StereoComposite, WritesAndReadsBack) {
  const Fixture f = fixture();
  CompositeOptions o;
  o.background_max_disparity = 5.F;
  cv::RNG rng(2);
  const auto c =
      make_stereo_composite(f.object, f.mask, f.background_left, f.background_right, o, rng);
  const easel::testing::ScratchDir dir;
  write_composite(dir / "c0", c, {{"object_image", "synthetic"}});
  const auto back = read_composite(dir / "c0");
  EXPECT_EQ(back.object_disparity, c.object_disparity);
  EXPECT_EQ(back.placement, c.placement);
  EXPECT_EQ(cv::norm(back.truth, c.truth, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(back.right, c.right, cv::NORM_INF), 0.0);
  EXPECT_THROW((void)read_composite(dir / "absent"), std::invalid_argument);
}

TEST(StereoComposite, RefusesBadInputs) {
  const Fixture f = fixture();
  CompositeOptions o;
  o.background_max_disparity = 5.F;
  cv::RNG rng(3);
  EXPECT_THROW((void)make_stereo_composite(f.object, cv::Mat::zeros(90, 120, CV_8U),
                                           f.background_left, f.background_right, o, rng),
               std::invalid_argument);
  EXPECT_THROW((void)make_stereo_composite(f.object, f.mask, f.background_left,
                                           f.background_right(cv::Rect(0, 0, 200, 200)), o, rng),
               std::invalid_argument);
  o.background_max_disparity = 250.F;
  EXPECT_THROW(
      (void)make_stereo_composite(f.object, f.mask, f.background_left, f.background_right, o, rng),
      std::invalid_argument);
}

}  // namespace
}  // namespace easel::composite
