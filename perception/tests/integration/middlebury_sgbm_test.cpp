// The SGBM wrapper against the published reproduction (ALGORITHMS.md §2.4, SGBM 5-direction
// column): the same OpenCV with the same parameters must land within ±0.5 points; a bigger gap
// means the wrapping changed something. Skips when ../shared is absent.

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "easel/perception/disparity.hpp"
#include "easel/perception/stereo_metrics.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::perception {
namespace {

struct Case {
  const char* scene;
  const char* left;
  const char* right;
  const char* truth;
  double scale;
  int num_disparities;
  double bad1, bad1_fill;  // ALGORITHMS.md §2.4
};

TEST(MiddleburySgbm, ReproducesTheSection24Table) {
  EASEL_REQUIRE_SHARED(root, "data/middlebury");
  const Case cases[] = {
      {"tsukuba", "im3.png", "im4.png", "disp3.pgm", 16.0, 16, 8.08, 6.74},
      {"venus", "im2.png", "im6.png", "disp2.pgm", 8.0, 32, 9.00, 3.65},
      {"teddy", "im2.png", "im6.png", "disp2.png", 4.0, 64, 24.26, 18.29},
      {"cones", "im2.png", "im6.png", "disp2.png", 4.0, 64, 21.57, 13.64},
  };
  for (const auto& c : cases) {
    const auto dir = root / c.scene;
    const cv::Mat left = cv::imread((dir / c.left).string(), cv::IMREAD_COLOR);
    const cv::Mat right = cv::imread((dir / c.right).string(), cv::IMREAD_COLOR);
    const cv::Mat truth = cv::imread((dir / c.truth).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(left.empty() || right.empty() || truth.empty()) << c.scene;
    DisparityOptions o;
    o.matcher = StereoMatcher::sgbm;
    o.num_disparities = c.num_disparities;
    o.p1 = 8 * 3 * 25;
    o.p2 = 32 * 3 * 25;
    const auto map = compute_disparity(left, right, o);
    EXPECT_NEAR(bad_pixel_rates(map, truth, c.scale).bad1, c.bad1, 0.5) << c.scene;
    EXPECT_NEAR(bad_pixel_rates(fill_invalid_disparity(map), truth, c.scale).bad1, c.bad1_fill, 0.5)
        << c.scene;
  }
}

}  // namespace
}  // namespace easel::perception
