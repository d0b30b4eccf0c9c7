#include "easel/planning/stroke_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "synthetic_target.hpp"

namespace easel::planning {
namespace {

using testing::three_band_ellipse;
using testing::unit_mapping;

StrokePlannerOptions small_brushes() {
  StrokePlannerOptions o;
  o.radii_mm = {6.0, 3.0, 1.5};
  o.max_stroke_length_mm = 80;
  return o;
}

// Fraction of each colour's pixels that lie under some footprint of a stroke of that colour.
double own_colour_coverage(const testing::Target& t, const std::vector<Stroke>& strokes) {
  cv::Mat covered(t.mask.size(), CV_8UC1, cv::Scalar(0));
  for (const auto& s : strokes) {
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      cv::Mat disk(t.mask.size(), CV_8UC1, cv::Scalar(0));
      cv::circle(disk,
                 cv::Point(static_cast<int>(std::lround(s.points[i].x)),
                           static_cast<int>(std::lround(s.points[i].y))),
                 static_cast<int>(std::lround(s.radius_px)), cv::Scalar(255), cv::FILLED);
      covered.setTo(255, disk & (t.labels == s.colour));
      if (i + 1 < s.points.size()) {
        cv::line(disk, cv::Point(s.points[i]), cv::Point(s.points[i + 1]), cv::Scalar(255),
                 static_cast<int>(2 * s.radius_px));
        covered.setTo(255, disk & (t.labels == s.colour));
      }
    }
  }
  return static_cast<double>(cv::countNonZero(covered & t.mask)) / cv::countNonZero(t.mask);
}

TEST(StrokePlanner, CoversNearlyEveryPixelWithItsOwnColour) {
  const auto t = three_band_ellipse();
  const perception::WindowedOrientationField field(t.mask);
  const auto strokes = plan_strokes(t.labels, t.mask, t.palette, field, unit_mapping(t.mask.size()),
                                    small_brushes());
  ASSERT_FALSE(strokes.empty());
  EXPECT_GT(own_colour_coverage(t, strokes), 0.98);
  for (const auto& s : strokes) {
    EXPECT_GE(s.colour, 0);
    EXPECT_LT(s.colour, 3);
    EXPECT_LE(path_length(s.points), 80.0 + 1e-9) << "stroke longer than max_stroke_length_mm";
  }
}

TEST(StrokePlanner, UsesLargeBrushesFirstAndOutlinesTheObject) {
  const auto t = three_band_ellipse();
  const perception::WindowedOrientationField field(t.mask);
  const auto strokes = plan_strokes(t.labels, t.mask, t.palette, field, unit_mapping(t.mask.size()),
                                    small_brushes());
  int outlines = 0, large = 0;
  int large_gain = 0, small_gain = 0;
  for (const auto& s : strokes) {
    outlines += s.kind == StrokeKind::outline;
    if (s.kind != StrokeKind::fill) continue;
    if (s.radius_px > 5.0) ++large, large_gain += s.gain_px;
    if (s.radius_px < 2.0) small_gain += s.gain_px;
  }
  EXPECT_GT(outlines, 0);
  EXPECT_GT(large, 0);
  EXPECT_GT(large_gain, small_gain) << "the big brush should do most of the filling";
}

TEST(StrokePlanner, StrokesFollowTheOrientationField) {
  // A wide horizontal bar of one colour: fill strokes run along it.
  testing::Target t;
  t.mask = cv::Mat(100, 200, CV_8UC1, cv::Scalar(0));
  cv::rectangle(t.mask, cv::Rect(10, 30, 180, 40), cv::Scalar(255), cv::FILLED);
  t.labels = cv::Mat(t.mask.size(), CV_8UC1, cv::Scalar(kNoLabel));
  t.labels.setTo(0, t.mask);
  t.palette.push_back({cv::Vec3b(50, 100, 150), perception::srgb_to_lab(cv::Vec3b(50, 100, 150))});
  const perception::WindowedOrientationField field(t.mask);
  auto o = small_brushes();
  o.outline = false;
  const auto strokes =
      plan_strokes(t.labels, t.mask, t.palette, field, unit_mapping(t.mask.size()), o);
  double along = 0.0, across = 0.0;
  for (const auto& s : strokes) {
    for (std::size_t i = 1; i < s.points.size(); ++i) {
      along += std::abs(s.points[i].x - s.points[i - 1].x);
      across += std::abs(s.points[i].y - s.points[i - 1].y);
    }
  }
  EXPECT_GT(along, 5.0 * across) << "strokes should run along the bar (the short ends turn them)";
}

TEST(StrokePlanner, RestrictsItselfToTheTodoRegion) {
  const auto t = three_band_ellipse();
  const perception::WindowedOrientationField field(t.mask);
  cv::Mat todo(t.mask.size(), CV_8UC1, cv::Scalar(0));
  cv::rectangle(todo, cv::Rect(20, 40, 30, 30), cv::Scalar(255), cv::FILLED);
  const auto strokes = plan_strokes(t.labels, t.mask, t.palette, field, unit_mapping(t.mask.size()),
                                    small_brushes(), todo);
  ASSERT_FALSE(strokes.empty());
  for (const auto& s : strokes) {
    EXPECT_EQ(s.kind, StrokeKind::fill) << "no outlines in a repair round";
    for (const auto& p : s.points) {
      EXPECT_TRUE(cv::Rect(14, 34, 42, 42).contains(cv::Point(p))) << p;
    }
  }
}

TEST(StrokePlanner, AStrokeIsWorthTheErrorOfThePixelsItPaintsFirst) {
  const auto t = three_band_ellipse();
  const perception::WindowedOrientationField field(t.mask);
  const auto mapping = unit_mapping(t.mask.size());
  for (const auto& s : plan_strokes(t.labels, t.mask, t.palette, field, mapping, small_brushes())) {
    EXPECT_DOUBLE_EQ(s.worth, s.gain_px) << "without an error image, the pixels it paints";
  }
  // Colour 2's pixels are ten times as wrong as the others: its strokes are worth ten per pixel.
  cv::Mat error(t.mask.size(), CV_32FC1, cv::Scalar(1.0));
  error.setTo(10.0, t.labels == 2);
  const auto weighted =
      plan_strokes(t.labels, t.mask, t.palette, field, mapping, small_brushes(), {}, error);
  ASSERT_FALSE(weighted.empty());
  for (const auto& s : weighted) {
    EXPECT_DOUBLE_EQ(s.worth, (s.colour == 2 ? 10.0 : 1.0) * s.gain_px);
  }
  EXPECT_THROW((void)plan_strokes(t.labels, t.mask, t.palette, field, mapping, small_brushes(), {},
                                  cv::Mat(t.mask.size(), CV_8UC1, cv::Scalar(1))),
               std::invalid_argument);
}

TEST(StrokePlanner, RejectsKRegionOutsideZeroToPi) {
  const auto t = three_band_ellipse();
  const perception::WindowedOrientationField field(t.mask);
  for (const double k : {0.0, -1.0, std::numbers::pi, 4.0}) {
    auto o = small_brushes();
    o.k_region = k;
    try {
      (void)plan_strokes(t.labels, t.mask, t.palette, field, unit_mapping(t.mask.size()), o);
      FAIL() << "k_region " << k << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("k_region"), std::string::npos) << e.what();
    }
  }
}

TEST(StrokePlanner, RejectsABrushLargerThanTheCanvas) {
  const auto t = three_band_ellipse();
  const perception::WindowedOrientationField field(t.mask);
  auto o = small_brushes();
  o.radii_mm = {100.0, 3.0};  // the canvas is 160 × 120 mm
  try {
    (void)plan_strokes(t.labels, t.mask, t.palette, field, unit_mapping(t.mask.size()), o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("radii_mm[0]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("larger than the canvas"), std::string::npos) << e.what();
  }
  o.radii_mm = {2.0, 4.0};
  EXPECT_THROW(
      (void)plan_strokes(t.labels, t.mask, t.palette, field, unit_mapping(t.mask.size()), o),
      std::invalid_argument);
}

TEST(StrokePlanner, RejectsAnEmptyMaskAndAPaletteLabelsMismatch) {
  auto t = three_band_ellipse();
  const perception::WindowedOrientationField field(t.mask);
  const auto mapping = unit_mapping(t.mask.size());
  const cv::Mat empty(t.mask.size(), CV_8UC1, cv::Scalar(0));
  try {
    (void)plan_strokes(t.labels, empty, t.palette, field, mapping, small_brushes());
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mask is empty"), std::string::npos) << e.what();
  }
  Palette two(t.palette.begin(), t.palette.begin() + 2);  // label 2 has no paint
  try {
    (void)plan_strokes(t.labels, t.mask, two, field, mapping, small_brushes());
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mismatch"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("label 2"), std::string::npos) << e.what();
  }
  const cv::Mat small_labels(10, 10, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW((void)plan_strokes(small_labels, t.mask, t.palette, field, mapping, small_brushes()),
               std::invalid_argument);
}

}  // namespace
}  // namespace easel::planning
