// The segmentation evaluation's scores on cases small enough to check by hand.

#include "segment_eval_support.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

namespace {

using easel::cli::segeval::score_alpha;

// 2×3: four unknown pixels with errors 128, 0, 255 and 191 (of 255); the sure pixels are wrong
// by as much as they can be, so that counting them would show.
TEST(ScoreAlpha, SumsAndAveragesOverTheUnknownRegionOnly) {
  const cv::Mat alpha = (cv::Mat_<std::uint8_t>(2, 3) << 255, 128, 255, 255, 0, 64);
  const cv::Mat truth = (cv::Mat_<std::uint8_t>(2, 3) << 0, 0, 255, 0, 255, 255);
  const cv::Mat trimap = (cv::Mat_<std::uint8_t>(2, 3) << 0, 128, 128, 128, 255, 128);
  const auto s = score_alpha(alpha, truth, trimap);
  EXPECT_NEAR(s.sad, (128.0 + 0.0 + 255.0 + 191.0) / 255.0 / 1000.0, 1e-12);
  EXPECT_NEAR(s.mse, (128.0 * 128.0 + 255.0 * 255.0 + 191.0 * 191.0) / (255.0 * 255.0) / 4.0,
              1e-12);
}

TEST(ScoreAlpha, IsZeroForTheTruthAndWithoutAnUnknownRegion) {
  const cv::Mat truth = (cv::Mat_<std::uint8_t>(2, 2) << 0, 100, 200, 255);
  const cv::Mat unknown(2, 2, CV_8UC1, cv::Scalar(128));
  const auto same = score_alpha(truth, truth, unknown);
  EXPECT_EQ(same.sad, 0.0);
  EXPECT_EQ(same.mse, 0.0);
  const cv::Mat sure = (cv::Mat_<std::uint8_t>(2, 2) << 0, 0, 255, 255);
  const auto none = score_alpha(255 - truth, truth, sure);
  EXPECT_EQ(none.sad, 0.0);
  EXPECT_EQ(none.mse, 0.0);
}

// One pixel wholly wrong in a 1000-pixel unknown region: SAD 1 (in thousands: 0.001), MSE 1 / 1000;
// one pixel 0.2 off: SAD 0.0002, MSE 0.04 / 1000.
TEST(ScoreAlpha, SadIsInThousandsAndMseIsPerUnknownPixel) {
  cv::Mat truth(10, 100, CV_8UC1, cv::Scalar(0));
  cv::Mat alpha = truth.clone();
  alpha.at<std::uint8_t>(3, 7) = 255;
  const cv::Mat unknown(10, 100, CV_8UC1, cv::Scalar(128));
  const auto full = score_alpha(alpha, truth, unknown);
  EXPECT_NEAR(full.sad, 1.0 / 1000.0, 1e-12);
  EXPECT_NEAR(full.mse, 1.0 / 1000.0, 1e-12);
  alpha.at<std::uint8_t>(3, 7) = 0;
  alpha.at<std::uint8_t>(5, 5) = 51;
  const auto fifth = score_alpha(alpha, truth, unknown);
  EXPECT_NEAR(fifth.sad, 0.2 / 1000.0, 1e-12);
  EXPECT_NEAR(fifth.mse, 0.04 / 1000.0, 1e-12);
}

}  // namespace
