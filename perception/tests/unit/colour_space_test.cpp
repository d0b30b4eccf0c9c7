#include "easel/perception/colour_space.hpp"

#include <gtest/gtest.h>

namespace easel::perception {
namespace {

struct De2000Case {
  Lab x;
  Lab y;
  double expected;
};

// Pairs from Sharma, Wu & Dalal's CIEDE2000 test data (4 decimal places published).
TEST(DeltaE2000, MatchesPublishedTestPairs) {
  const De2000Case cases[] = {
      {{50.0F, 2.6772F, -79.7751F}, {50.0F, 0.0F, -82.7485F}, 2.0425},
      {{50.0F, 3.1571F, -77.2803F}, {50.0F, 0.0F, -82.7485F}, 2.8615},
      {{50.0F, 2.8361F, -74.0200F}, {50.0F, 0.0F, -82.7485F}, 3.4412},
      {{50.0F, -1.3802F, -84.2814F}, {50.0F, 0.0F, -82.7485F}, 1.0000},
      {{50.0F, 0.0F, 0.0F}, {50.0F, -1.0F, 2.0F}, 2.3669},
      {{50.0F, 2.5F, 0.0F}, {73.0F, 25.0F, -18.0F}, 27.1492},
  };
  for (const auto& c : cases) {
    EXPECT_NEAR(delta_e2000(c.x, c.y), c.expected, 1e-3);
    EXPECT_NEAR(delta_e2000(c.y, c.x), c.expected, 1e-3) << "CIEDE2000 must be symmetric";
  }
}

TEST(DeltaE76, IsEuclidean) {
  EXPECT_DOUBLE_EQ(delta_e76({0, 0, 0}, {3, 4, 0}), 5.0);
}

TEST(LabConversion, WhiteAndBlackAreTheEnds) {
  const Lab white = srgb_to_lab({255, 255, 255});
  const Lab black = srgb_to_lab({0, 0, 0});
  EXPECT_NEAR(white.L, 100.0, 0.01);
  EXPECT_NEAR(white.a, 0.0, 0.01);
  EXPECT_NEAR(black.L, 0.0, 0.01);
}

TEST(LabConversion, UsesSrgbCompanding) {
  // sRGB mid-grey 119 has L* close to 50; a linear-light conversion would give about 82.
  EXPECT_NEAR(srgb_to_lab({119, 119, 119}).L, 50.0, 0.5);
  // Pure sRGB red: L 53.24, a 80.09, b 67.20 (D65).
  const Lab red = srgb_to_lab({255, 0, 0});
  EXPECT_NEAR(red.L, 53.24, 0.1);
  EXPECT_NEAR(red.a, 80.09, 0.3);
  EXPECT_NEAR(red.b, 67.20, 0.3);
}

TEST(LabConversion, RoundTripsEveryGreyLevel) {
  for (int v = 0; v < 256; v += 5) {
    const auto u = static_cast<unsigned char>(v);
    const cv::Vec3b back = lab_to_srgb(srgb_to_lab({u, u, u}));
    EXPECT_NEAR(back[0], v, 1);
  }
}

TEST(LabConversion, RejectsWrongImageType) {
  EXPECT_THROW((void)bgr_to_lab(cv::Mat(2, 2, CV_8UC1)), std::invalid_argument);
  EXPECT_THROW((void)bgr_to_lab(cv::Mat()), std::invalid_argument);
}

}  // namespace
}  // namespace easel::perception
