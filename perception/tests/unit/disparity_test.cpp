#include "easel/perception/disparity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "synthetic_stereo.hpp"

namespace easel::perception {
namespace {

using testing::ellipse_mask;
using testing::render_planes;

float median_valid(const DisparityMap& map, const cv::Mat& region) {
  std::vector<float> v;
  for (int y = 0; y < map.disparity.rows; ++y) {
    for (int x = 0; x < map.disparity.cols; ++x) {
      if (region.at<unsigned char>(y, x) != 0 && map.valid.at<unsigned char>(y, x) != 0) {
        v.push_back(map.disparity.at<float>(y, x));
      }
    }
  }
  if (v.empty()) return -100.F;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

class MatcherTest : public ::testing::TestWithParam<StereoMatcher> {};

TEST_P(MatcherTest, RecoversBothPlaneDisparities) {
  const cv::Size size(320, 240);
  const cv::Mat object = ellipse_mask(size, {190, 120}, {60, 50});
  const auto pair = render_planes(size, 9, object, 23, 11U);
  DisparityOptions options;
  options.matcher = GetParam();
  options.num_disparities = 32;
  options.block_size = GetParam() == StereoMatcher::bm ? 9 : 5;
  const DisparityMap map = compute_disparity(pair.left, pair.right, options);
  ASSERT_EQ(map.disparity.type(), CV_32F);
  ASSERT_EQ(map.valid.type(), CV_8U);

  cv::Mat inner_object, background_region;
  cv::erode(object, inner_object, cv::Mat(), {-1, -1}, 6);
  cv::dilate(object, background_region, cv::Mat(), {-1, -1}, 30);
  background_region = ~background_region;
  background_region.colRange(0, 40).setTo(0);  // no match exists left of the search range
  EXPECT_NEAR(median_valid(map, inner_object), 23.F, 0.25F);
  EXPECT_NEAR(median_valid(map, background_region), 9.F, 0.25F);
  EXPECT_LT(map.invalid_fraction(), 0.35);
  // Invalid pixels carry the documented marker, valid ones lie in the search range.
  double lo = 0, hi = 0;
  cv::minMaxLoc(map.disparity, &lo, &hi, nullptr, nullptr, map.valid);
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(hi, 32.0);
  EXPECT_EQ(cv::countNonZero(map.disparity == DisparityMap::kInvalidDisparity),
            static_cast<int>(map.valid.total()) - cv::countNonZero(map.valid));
}

INSTANTIATE_TEST_SUITE_P(AllMatchers, MatcherTest,
                         ::testing::Values(StereoMatcher::sgbm_3way, StereoMatcher::sgbm,
                                           StereoMatcher::sgbm_hh, StereoMatcher::bm),
                         [](const auto& info) { return to_string(info.param); });

TEST(Disparity, AcceptsGreyPairs) {
  const auto pair = render_planes({200, 120}, 12, {}, 0, 3U);
  cv::Mat l, r;
  cv::cvtColor(pair.left, l, cv::COLOR_BGR2GRAY);
  cv::cvtColor(pair.right, r, cv::COLOR_BGR2GRAY);
  DisparityOptions options;
  options.num_disparities = 16;
  const auto map = compute_disparity(l, r, options);
  const cv::Mat region = cv::Mat::zeros(l.size(), CV_8U);
  region(cv::Rect(40, 10, 150, 100)).setTo(255);
  EXPECT_NEAR(median_valid(map, region), 12.F, 0.25F);
}

TEST(Disparity, RefusesBadInputsNamingThem) {
  const auto pair = render_planes({200, 120}, 5, {}, 0, 3U);
  auto message_of = [](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message_of([&] {
              (void)compute_disparity(pair.left, pair.right(cv::Rect(0, 0, 199, 120)));
            }).find("right: size 199x120 differs from left's 200x120"),
            std::string::npos);
  cv::Mat grey;
  cv::cvtColor(pair.right, grey, cv::COLOR_BGR2GRAY);
  EXPECT_NE(message_of([&] { (void)compute_disparity(pair.left, grey); }).find("channels"),
            std::string::npos);
  cv::Mat deep;
  pair.left.convertTo(deep, CV_16U, 257.0);
  EXPECT_NE(message_of([&] { (void)compute_disparity(deep, deep); }).find("left: only 8-bit"),
            std::string::npos);
  EXPECT_NE(message_of([&] {
              (void)compute_disparity(cv::Mat(), pair.right);
            }).find("left: image is empty"),
            std::string::npos);
  DisparityOptions options;
  options.num_disparities = 40;
  EXPECT_NE(message_of([&] {
              (void)compute_disparity(pair.left, pair.right, options);
            }).find("num_disparities"),
            std::string::npos);
  options.num_disparities = 256;
  EXPECT_NE(message_of([&] {
              (void)compute_disparity(pair.left, pair.right, options);
            }).find("image width 200"),
            std::string::npos);
  options = {};
  options.block_size = 4;
  EXPECT_NE(message_of([&] {
              (void)compute_disparity(pair.left, pair.right, options);
            }).find("block_size"),
            std::string::npos);
  options = {};
  options.p1 = 500;
  options.p2 = 400;
  EXPECT_NE(message_of([&] { (void)compute_disparity(pair.left, pair.right, options); }).find("p2"),
            std::string::npos);
  EXPECT_THROW((void)parse_stereo_matcher("sgm", "disparity.matcher"), std::invalid_argument);
  EXPECT_EQ(parse_stereo_matcher("bm"), StereoMatcher::bm);
}

DisparityMap hand_made_map() {
  DisparityMap map;
  map.disparity = (cv::Mat_<float>(2, 6) << 4.F, -1.F, -1.F, 7.5F, -1.F, 2.0625F,  //
                   -1.F, -1.F, -1.F, -1.F, -1.F, -1.F);
  map.valid = map.disparity >= 0.F;
  return map;
}

TEST(Disparity, SixteenBitEncodingRoundTripsWithZeroInvalid) {
  const DisparityMap map = hand_made_map();
  const cv::Mat encoded = encode_disparity_16u(map);
  ASSERT_EQ(encoded.type(), CV_16UC1);
  EXPECT_EQ(encoded.at<unsigned short>(0, 0), 64);
  EXPECT_EQ(encoded.at<unsigned short>(0, 1), 0);
  EXPECT_EQ(encoded.at<unsigned short>(0, 5), 33);
  const DisparityMap back = decode_disparity_16u(encoded);
  EXPECT_EQ(cv::norm(back.valid, map.valid, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(back.disparity, map.disparity, cv::NORM_INF), 0.0);
  EXPECT_THROW((void)decode_disparity_16u(cv::Mat(2, 2, CV_8U)), std::invalid_argument);
}

TEST(Disparity, FillUsesTheFartherNeighbourPerRow) {
  const DisparityMap filled = fill_invalid_disparity(hand_made_map());
  EXPECT_FLOAT_EQ(filled.disparity.at<float>(0, 1), 4.F);      // min(4, 7.5)
  EXPECT_FLOAT_EQ(filled.disparity.at<float>(0, 4), 2.0625F);  // min(7.5, 2.0625)
  EXPECT_EQ(filled.valid.at<unsigned char>(0, 2), 255);
  EXPECT_EQ(filled.valid.at<unsigned char>(1, 3), 0);  // a row with no valid pixel stays invalid
}

TEST(Disparity, ColourisedInvalidPixelsAreBlack) {
  const cv::Mat colour = colourize_disparity(hand_made_map());
  ASSERT_EQ(colour.type(), CV_8UC3);
  EXPECT_EQ(colour.at<cv::Vec3b>(0, 1), cv::Vec3b(0, 0, 0));
  EXPECT_NE(colour.at<cv::Vec3b>(0, 3), cv::Vec3b(0, 0, 0));
}

TEST(Disparity, PointsFromQFollowFocalTimesBaselineOverDisparity) {
  const double f = 500.0, b = 0.1, cx = 3.0, cy = 1.0;
  const cv::Mat Q =
      (cv::Mat_<double>(4, 4) << 1, 0, 0, -cx, 0, 1, 0, -cy, 0, 0, 0, f, 0, 0, 1.0 / b, 0);
  const cv::Mat points = points_from_disparity(hand_made_map(), Q);
  ASSERT_EQ(points.type(), CV_32FC3);
  EXPECT_NEAR(points.at<cv::Vec3f>(0, 0)[2], f * b / 4.0, 1e-4);
  EXPECT_NEAR(points.at<cv::Vec3f>(0, 3)[2], f * b / 7.5, 1e-4);
  EXPECT_NEAR(points.at<cv::Vec3f>(0, 0)[0], (0.0 - cx) * b / 4.0, 1e-4);
  EXPECT_TRUE(std::isnan(points.at<cv::Vec3f>(0, 1)[2]));
  EXPECT_THROW((void)points_from_disparity(hand_made_map(), cv::Mat::eye(3, 3, CV_64F)),
               std::invalid_argument);
}

}  // namespace
}  // namespace easel::perception
