// GrabCut's colour mixtures and its energy on the box's coarse grid (perception/src/box_cut.hpp,
// colour_gmm.hpp): the parts the box guidance builds its cut from.

#include "box_cut.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "colour_gmm.hpp"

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

// A textured wall (two colours in speckles) with a red-brown disc in front of it.
struct Scene {
  cv::Mat image, object;
};
Scene scene() {
  Scene s;
  const cv::Size size(200, 160);
  cv::RNG rng(11);
  s.image = cv::Mat(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      s.image.at<cv::Vec3b>(y, x) =
          rng.uniform(0, 2) == 0 ? cv::Vec3b(120, 140, 110) : cv::Vec3b(160, 150, 180);
    }
  }
  s.object = cv::Mat::zeros(size, CV_8UC1);
  cv::circle(s.object, {100, 80}, 40, cv::Scalar(255), cv::FILLED);
  s.image.setTo(cv::Scalar(40, 60, 170), s.object);
  // A camera's noise: no colour is exactly repeated (the energy's boundary cells are measured
  // under their cell's side's mixture, so a noiseless colour there would be infinitely unlikely).
  cv::Mat noise(size, CV_8UC3);
  rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(6));
  cv::add(s.image, noise, s.image, cv::noArray(), CV_8UC3);
  return s;
}

double iou(const cv::Mat& a, const cv::Mat& b) {
  return static_cast<double>(cv::countNonZero(a & b)) /
         static_cast<double>(cv::countNonZero(a | b));
}

TEST(BoxCut, CutsTheObjectOutOfATexturedWallOnACoarseGrid) {
  const Scene s = scene();
  BoxSeedOptions o;
  o.cut_cells = 400;  // 4 x 4 px cells: the cut is only as fine as its grid
  const BoxCut grid(s.image, cv::Rect(50, 30, 100, 100), o);
  const cv::Mat cut = grid.cut();
  ASSERT_FALSE(cut.empty());
  EXPECT_GT(iou(cut, s.object), 0.9);
  EXPECT_EQ(cv::countNonZero(cut(cv::Rect(0, 0, 50, 160))), 0) << "foreground outside the box";
}

TEST(BoxCut, TheObjectHasALowerEnergyThanTheBoxOrAShiftedDisc) {
  const Scene s = scene();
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
  const Scene s = scene();
  BoxSeedOptions o;
  o.cut_cells = 100;  // 18 px cells: the 1-px rim outside the box is no cell of its own
  const BoxCut grid(s.image, cv::Rect(1, 1, 198, 158), o);
  EXPECT_TRUE(grid.cut().empty());
}

}  // namespace
}  // namespace easel::perception::detail
