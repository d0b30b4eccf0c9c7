#include "easel/perception/stereo_metrics.hpp"

#include <gtest/gtest.h>

namespace easel::perception {
namespace {

TEST(BadPixelRates, CountsErrorsInvalidAndIgnoresUnknownAndBorder) {
  DisparityMap map;
  map.disparity = (cv::Mat_<float>(1, 6) << 10.F, 11.5F, 12.5F, -1.F, 3.F, 99.F);
  map.valid = map.disparity >= 0.F;
  // GT scale 4: disparities 10, 10, 10, 10, 0 (unknown), 10.
  const cv::Mat truth = (cv::Mat_<unsigned char>(1, 6) << 40, 40, 40, 40, 0, 40);
  const auto r = bad_pixel_rates(map, truth, 4.0, 0);
  EXPECT_EQ(r.scored, 5);
  EXPECT_DOUBLE_EQ(r.bad1, 100.0 * 4 / 5);  // 1.5, 2.5, invalid, 89
  EXPECT_DOUBLE_EQ(r.bad2, 100.0 * 3 / 5);  // 2.5, invalid, 89
  EXPECT_DOUBLE_EQ(r.invalid, 100.0 / 5);
  const cv::Mat tall = cv::repeat(truth, 5, 1);
  DisparityMap tall_map{cv::repeat(map.disparity, 5, 1), cv::repeat(map.valid, 5, 1)};
  EXPECT_EQ(bad_pixel_rates(tall_map, tall, 4.0, 1).scored,
            3 * 3);  // rows 1..3, columns 1..3 scored
  EXPECT_THROW((void)bad_pixel_rates(map, tall, 4.0, 0), std::invalid_argument);
  EXPECT_THROW((void)bad_pixel_rates(map, truth, 0.0, 0), std::invalid_argument);
}

}  // namespace
}  // namespace easel::perception
