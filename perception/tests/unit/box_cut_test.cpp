// GrabCut's colour mixtures and its energy on the box's coarse grid (perception/src/box_cut.hpp,
// colour_gmm.hpp): the parts the box guidance builds its cut from.

#include "box_cut.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "colour_gmm.hpp"
#include "grid_scene.hpp"

namespace easel::perception::detail {
namespace {

ColourPoints two_clusters(int n) {
  ColourPoints p;
  cv::RNG rng(3);
  for (int i = 0; i < n; ++i) {
    const float base = i % 2 == 0 ? 40.F : 200.F;
    p.c0.push_back(base + static_cast<float>(rng.gaussian(4)));
    p.c1.push_back(base + static_cast<float>(rng.gaussian(4)));
    p.c2.push_back(base + static_cast<float>(rng.gaussian(4)));
  }
  return p;
}

TEST(ColourGmm, AMixtureKeepsTwoModesApartWhereOneGaussianWouldPeakBetweenThem) {
  ColourGmm gmm(5, 1.0);
  gmm.initialise(two_clusters(2000));
  const double at_mode = gmm.neg_log_density({40, 40, 40});
  const double other_mode = gmm.neg_log_density({200, 200, 200});
  const double between = gmm.neg_log_density({120, 120, 120});
  EXPECT_LT(at_mode, between - 10);
  EXPECT_LT(other_mode, between - 10);
  gmm.refit(two_clusters(2000));
  EXPECT_LT(gmm.neg_log_density({40, 40, 40}), gmm.neg_log_density({120, 120, 120}) - 10);
}

TEST(ColourGmm, FewerDistinctColoursThanComponentsStillGiveAFiniteDensity) {
  ColourPoints p;
  for (int i = 0; i < 50; ++i) {
    p.c0.push_back(10.F);
    p.c1.push_back(20.F);
    p.c2.push_back(30.F);
  }
  ColourGmm gmm(5, 1.0);
  gmm.initialise(p);
  EXPECT_TRUE(std::isfinite(gmm.neg_log_density({10, 20, 30})));
  EXPECT_TRUE(std::isfinite(gmm.neg_log_density({250, 0, 250})));
  EXPECT_LT(gmm.neg_log_density({10, 20, 30}), gmm.neg_log_density({250, 0, 250}));
}

using perception::testing::disc_on_textured_wall;
using perception::testing::iou;

TEST(BoxCut, CutsTheObjectOutOfATexturedWallOnACoarseGrid) {
  const auto s = disc_on_textured_wall();
  BoxSeedOptions o;
  o.cut_cells = 400;  // 4 x 4 px cells: the cut is only as fine as its grid
  const BoxCut grid(s.image, cv::Rect(50, 30, 100, 100), o);
  const cv::Mat cut = grid.cut();
  ASSERT_FALSE(cut.empty());
  EXPECT_GT(iou(cut, s.object), 0.9);
  EXPECT_EQ(cv::countNonZero(cut(cv::Rect(0, 0, 50, 160))), 0) << "foreground outside the box";
}

TEST(BoxCut, TheObjectHasALowerEnergyThanTheBoxOrAShiftedDisc) {
  const auto s = disc_on_textured_wall();
  const cv::Rect box(50, 30, 100, 100);
  const BoxCut grid(s.image, box, BoxSeedOptions{});
  cv::Mat whole_box = cv::Mat::zeros(s.image.size(), CV_8UC1);
  whole_box(box).setTo(255);
  cv::Mat shifted = cv::Mat::zeros(s.image.size(), CV_8UC1);
  cv::circle(shifted, {110, 90}, 40, cv::Scalar(255), cv::FILLED);
  const double object = grid.energy(s.object);
  EXPECT_LT(object, grid.energy(whole_box));
  EXPECT_LT(object, grid.energy(shifted));
}

TEST(BoxCut, ABoxThatLeavesTooLittleOutsideGivesNoCut) {
  const auto s = disc_on_textured_wall();
  BoxSeedOptions o;
  o.cut_cells = 100;  // 18 px cells: the 1-px rim outside the box is no cell of its own
  const BoxCut grid(s.image, cv::Rect(1, 1, 198, 158), o);
  EXPECT_TRUE(grid.cut().empty());
}

}  // namespace
}  // namespace easel::perception::detail
