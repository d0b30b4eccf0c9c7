// GrabCut's energy over the whole image on a coarse grid, with a trimap's sure pixels fixed
// (perception/src/scribble_cut.hpp): what the scribble guidance refines CIFS's cut with.

#include "scribble_cut.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "easel/perception/trimap_labels.hpp"
#include "grid_scene.hpp"

namespace easel::perception::detail {
namespace {

using perception::testing::iou;

// The disc on its textured wall (grid_scene.hpp), and scribbles: a stroke across the disc, a
// frame of strokes on the wall.
struct Scene {
  cv::Mat image, object, scribbles;
};
Scene scene() {
  const auto disc = perception::testing::disc_on_textured_wall();
  Scene s{disc.image, disc.object, cv::Mat(disc.image.size(), CV_8UC1, cv::Scalar(kTrimapUnknown))};
  cv::line(s.scribbles, {80, 80}, {120, 80}, cv::Scalar(kTrimapForeground), 3);
  cv::rectangle(s.scribbles, cv::Rect(20, 10, 160, 140), cv::Scalar(kTrimapBackground), 3);
  return s;
}

cv::Mat left_half(const cv::Mat& object) {
  cv::Mat half = object.clone();
  half(cv::Rect(100, 0, 100, object.rows)).setTo(0);
  return half;
}

TEST(ScribbleCut, TakesBackTheHalfOfTheObjectItsStartLost) {
  const Scene s = scene();
  ScribbleCutOptions o;
  o.cut_cells = 2000;  // 4 x 4 px cells
  const ScribbleCut grid(s.image, s.scribbles, o);
  EXPECT_EQ(grid.scale(), 4);
  const cv::Mat cut = grid.cut(left_half(s.object));
  ASSERT_FALSE(cut.empty());
  EXPECT_GT(iou(cut, s.object), 0.9);
}

TEST(ScribbleCut, ThePixelRefinementPutsTheLineOnTheEdgeRatherThanOnTheGrid) {
  // 8 x 8 px cells: the grid's line is off the disc's rim by up to a cell.
  const Scene s = scene();
  ScribbleCutOptions o;
  o.cut_cells = 500;
  const cv::Mat refined = ScribbleCut(s.image, s.scribbles, o).cut(s.object);
  o.refine_band = 0;
  const cv::Mat grid = ScribbleCut(s.image, s.scribbles, o).cut(s.object);
  ASSERT_FALSE(refined.empty());
  ASSERT_FALSE(grid.empty());
  const int wrong_refined = cv::countNonZero(refined != s.object);
  const int wrong_grid = cv::countNonZero(grid != s.object);
  EXPECT_LT(2 * wrong_refined, wrong_grid);
  EXPECT_GT(iou(refined, s.object), 0.99);
}

TEST(ScribbleCut, KeepsTheScribbledPixelsWhateverTheirColour) {
  Scene s = scene();
  // A foreground stroke on the wall, away from the disc: the colours say background, the
  // person says foreground.
  cv::line(s.scribbles, {150, 30}, {170, 30}, cv::Scalar(kTrimapForeground), 3);
  const ScribbleCut grid(s.image, s.scribbles, ScribbleCutOptions{});
  const cv::Mat cut = grid.cut(s.object);
  ASSERT_FALSE(cut.empty());
  EXPECT_EQ(cv::countNonZero((s.scribbles == kTrimapForeground) & (cut == 0)), 0);
  EXPECT_EQ(cv::countNonZero((s.scribbles == kTrimapBackground) & (cut != 0)), 0);
}

TEST(ScribbleCut, TheGeodesicLeanGivesAPixelTheSideOfTheNearerStrokes) {
  // A flat wall: both mixtures, fitted to a start around the foreground stroke, model the same
  // colours, so they say nothing; the lean puts the line between the strokes.
  const Scene s = scene();
  cv::Mat wall(s.image.size(), CV_8UC3, cv::Scalar(120, 140, 110));
  cv::Mat noise(wall.size(), CV_8UC3);
  cv::RNG(5).fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(2));
  cv::add(wall, noise, wall, cv::noArray(), CV_8UC3);
  cv::Mat start = cv::Mat::zeros(wall.size(), CV_8UC1);
  cv::circle(start, {100, 80}, 25, cv::Scalar(255), cv::FILLED);
  ScribbleCutOptions o;
  const cv::Mat with_lean = ScribbleCut(wall, s.scribbles, o).cut(start);
  o.geodesic_weight = 0;
  const cv::Mat without = ScribbleCut(wall, s.scribbles, o).cut(start);
  ASSERT_FALSE(with_lean.empty());
  ASSERT_FALSE(without.empty());
  // 20 px above the stroke, 50 px below the frame's top stroke; 10 px below the frame.
  EXPECT_EQ(with_lean.at<std::uint8_t>(60, 100), 255);
  EXPECT_EQ(with_lean.at<std::uint8_t>(20, 100), 0);
  EXPECT_EQ(without.at<std::uint8_t>(60, 100), 0);
}

TEST(ScribbleCut, AStartWithNoForegroundGivesNoCut) {
  const Scene s = scene();
  const ScribbleCut grid(s.image, s.scribbles, ScribbleCutOptions{});
  EXPECT_TRUE(grid.cut(cv::Mat::zeros(s.image.size(), CV_8UC1)).empty());
}

}  // namespace
}  // namespace easel::perception::detail
