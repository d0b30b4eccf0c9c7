#include "easel/perception/trimap.hpp"

#include <gtest/gtest.h>

namespace easel::perception {
namespace {

cv::Mat square_mask() {
  cv::Mat m = cv::Mat::zeros(200, 300, CV_8U);
  m(cv::Rect(100, 50, 100, 100)).setTo(255);
  return m;
}

TEST(Trimap, ErosionsAndDilationsSetTheBand) {
  TrimapOptions o;
  o.erosions = 5;
  o.dilations = 8;
  const Trimap t = make_trimap(square_mask(), o);
  ASSERT_EQ(t.labels.type(), CV_8U);
  EXPECT_EQ(t.erosions, 5);
  EXPECT_EQ(t.dilations, 8);
  // 3×3 steps on a square: n erosions shrink it by n on each side, n dilations grow it by n.
  EXPECT_EQ(cv::countNonZero(t.labels == kTrimapForeground), 90 * 90);
  EXPECT_EQ(cv::countNonZero(t.labels == kTrimapUnknown), 116 * 116 - 90 * 90);
  EXPECT_EQ(cv::countNonZero(t.labels == kTrimapBackground), 300 * 200 - 116 * 116);
  EXPECT_EQ(t.labels.at<unsigned char>(100, 150), kTrimapForeground);
  EXPECT_EQ(t.labels.at<unsigned char>(50, 100), kTrimapUnknown);
  EXPECT_EQ(t.labels.at<unsigned char>(0, 0), kTrimapBackground);
  EXPECT_NEAR(t.share(kTrimapForeground), 8100.0 / 60000.0, 1e-12);
}

TEST(Trimap, DefaultCountsScaleWithTheImage) {
  const TrimapOptions o;
  EXPECT_EQ(resolved_erosions(o, {280, 200}), 4);
  EXPECT_EQ(resolved_dilations(o, {280, 200}), 6);
  EXPECT_EQ(resolved_erosions(o, {640, 480}), 10);
  EXPECT_EQ(resolved_dilations(o, {640, 480}), 14);
  EXPECT_EQ(resolved_erosions(o, {20, 20}), 1);  // never zero
  const Trimap t = make_trimap(square_mask(), o);
  EXPECT_EQ(t.erosions, 4);
  EXPECT_EQ(t.dilations, 6);
}

TEST(Trimap, RefusesMasksWithNothingToMark) {
  EXPECT_THROW((void)make_trimap(cv::Mat::zeros(50, 50, CV_8U)), std::invalid_argument);
  EXPECT_THROW((void)make_trimap(cv::Mat(50, 50, CV_8UC3, cv::Scalar::all(255))),
               std::invalid_argument);
  EXPECT_THROW((void)make_trimap(cv::Mat()), std::invalid_argument);
  cv::Mat thin = cv::Mat::zeros(100, 100, CV_8U);
  thin.row(50).setTo(255);
  try {
    (void)make_trimap(thin);
    FAIL() << "no error for a mask the erosions remove";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no sure foreground"), std::string::npos);
  }
  TrimapOptions o;
  o.erosion_fraction = 0.0;
  EXPECT_THROW((void)make_trimap(square_mask(), o), std::invalid_argument);
}

}  // namespace
}  // namespace easel::perception
