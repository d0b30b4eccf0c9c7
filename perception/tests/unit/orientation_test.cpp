#include "easel/perception/orientation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

namespace easel::perception {
namespace {

constexpr double kPi = std::numbers::pi;

cv::Mat rectangle_mask() {
  cv::Mat m(200, 300, CV_8UC1, cv::Scalar(0));
  cv::rectangle(m, cv::Rect(50, 60, 200, 80), cv::Scalar(255), cv::FILLED);
  return m;
}

TEST(BoundarySamples, LieOnTheBoundaryWithGradientAcrossIt) {
  const auto samples = boundary_samples(rectangle_mask());
  ASSERT_FALSE(samples.empty());
  for (const auto& s : samples) {
    EXPECT_GT(s.weight, 0.F);
    // Away from corners, a sample on the top/bottom edge has a vertical gradient: cos 2θ = −1.
    if (s.position.x > 60 && s.position.x < 240 && (s.position.y < 62 || s.position.y > 138)) {
      EXPECT_LT(s.doubled[0] / s.weight, -0.99F);
    }
  }
}

TEST(BoundarySamples, RejectsBadMasks) {
  EXPECT_THROW((void)boundary_samples(cv::Mat()), std::invalid_argument);
  EXPECT_THROW((void)boundary_samples(cv::Mat(10, 10, CV_32F, cv::Scalar(0))),
               std::invalid_argument);
}

TEST(WindowedOrientationField, FollowsTheNearestEdgeOfARectangle) {
  const WindowedOrientationField field(rectangle_mask());
  // Near the top edge the stroke runs horizontally, near the left edge vertically.
  const auto top = field.at({150.0, 64.0});
  ASSERT_TRUE(top.valid);
  EXPECT_NEAR(std::abs(top.tangent.x), 1.0, 1e-3);
  const auto left = field.at({54.0, 100.0});
  ASSERT_TRUE(left.valid);
  EXPECT_NEAR(std::abs(left.tangent.y), 1.0, 1e-3);
}

TEST(WindowedOrientationField, GrowsTheWindowWhereThereIsNoData) {
  WindowedOrientationOptions o;
  o.window_radius_px = 8.0;
  const WindowedOrientationField field(rectangle_mask(), o);
  const auto near = field.at({150.0, 62.0});
  const auto centre = field.at({150.0, 100.0});  // 40 px from the long edges
  ASSERT_TRUE(centre.valid);
  EXPECT_DOUBLE_EQ(near.window_radius_px, 8.0);
  EXPECT_GT(centre.window_radius_px, 40.0);
  // The long edges dominate: the interior of a wide rectangle strokes horizontally.
  EXPECT_GT(std::abs(centre.tangent.x), 0.95);
}

TEST(WindowedOrientationField, AveragesAxiallySoOppositeSidesOfAThinPartAgree) {
  // A thin horizontal bar: its two long edges have opposite gradient vectors (up, down). Plain
  // vector averaging would cancel them; doubled angles add them.
  cv::Mat m(100, 200, CV_8UC1, cv::Scalar(0));
  cv::rectangle(m, cv::Rect(20, 47, 160, 6), cv::Scalar(255), cv::FILLED);
  const WindowedOrientationField field(m);
  const auto s = field.at({100.0, 50.0});
  ASSERT_TRUE(s.valid);
  EXPECT_GT(std::abs(s.tangent.x), 0.99);
  EXPECT_GT(s.confidence, 0.9);
}

TEST(WindowedOrientationField, RejectsBadOptionsAndMasksWithoutBoundary) {
  WindowedOrientationOptions o;
  o.window_growth = 1.0;
  EXPECT_THROW(WindowedOrientationField(rectangle_mask(), o), std::invalid_argument);
  o = {};
  o.window_radius_px = 0.0;
  EXPECT_THROW(WindowedOrientationField(rectangle_mask(), o), std::invalid_argument);
  EXPECT_THROW(WindowedOrientationField(cv::Mat(50, 50, CV_8UC1, cv::Scalar(0))),
               std::invalid_argument);
}

// Mean axial error against the tangent of the nearest boundary point, in a band inside the shape.
double ellipse_band_error(const OrientationField& field, const cv::Mat& mask, cv::Point2d c,
                          double a, double b) {
  double sum = 0.0;
  int n = 0;
  for (int y = 0; y < mask.rows; y += 3) {
    for (int x = 0; x < mask.cols; x += 3) {
      if (mask.at<unsigned char>(y, x) == 0) continue;
      // Nearest boundary point by dense sampling of the ellipse.
      double best = 1e18, best_t = 0.0;
      for (int k = 0; k < 720; ++k) {
        const double t = k * kPi / 360.0;
        const double d = std::hypot(c.x + a * std::cos(t) - x, c.y + b * std::sin(t) - y);
        if (d < best) best = d, best_t = t;
      }
      if (best > 12.0) continue;
      const double truth = std::atan2(b * std::cos(best_t), -a * std::sin(best_t));
      const auto s = field.at({static_cast<double>(x), static_cast<double>(y)});
      sum += axial_angle_difference(std::atan2(s.tangent.y, s.tangent.x), truth);
      ++n;
    }
  }
  return sum / n;
}

TEST(OrientationFields, WindowedIsCloseToTheTrueTangentOfAnEllipse) {
  cv::Mat m(240, 320, CV_8UC1, cv::Scalar(0));
  cv::ellipse(m, {160, 120}, {120, 70}, 0, 0, 360, cv::Scalar(255), cv::FILLED);
  const WindowedOrientationField windowed(m);
  const double err = ellipse_band_error(windowed, m, {160, 120}, 120, 70);
  EXPECT_LT(err, 5.0 * kPi / 180.0);
}

TEST(OrientationFields, GlobalRbfInterpolatesTheBoundary) {
  cv::Mat m(240, 320, CV_8UC1, cv::Scalar(0));
  cv::ellipse(m, {160, 120}, {120, 70}, 0, 0, 360, cv::Scalar(255), cv::FILLED);
  GlobalRbfOrientationOptions o;
  o.max_centres = 300;
  const GlobalRbfOrientationField global(m, o);
  EXPECT_LE(global.centre_count(), 300);
  const double err = ellipse_band_error(global, m, {160, 120}, 120, 70);
  EXPECT_LT(err, 20.0 * kPi / 180.0);
}

TEST(RenderOrientation, MapsHorizontalStrokesToTheMiddleAndVerticalToTheEnds) {
  const cv::Mat m = rectangle_mask();
  const WindowedOrientationField field(m);
  const cv::Mat img = render_orientation(field, m.size());
  ASSERT_EQ(img.type(), CV_8UC1);
  // Top edge: vertical gradient θ = ±π/2 → 0 or 255 ends; left edge: θ = 0 → 127.
  const int top = img.at<unsigned char>(62, 150);
  EXPECT_TRUE(top <= 2 || top >= 253) << top;
  EXPECT_NEAR(img.at<unsigned char>(100, 52), 127, 2);
  const cv::Mat b = render_boundary_orientation(field.samples(), m.size());
  EXPECT_EQ(b.at<unsigned char>(100, 100), 0);
}

// The picture evaluates the field on a grid and interpolates: it must look like the field
// evaluated everywhere (an axial angle off by a few levels at most, away from the few pixels where
// the axis turns fast), at a sixteenth of the evaluations.
TEST(RenderOrientation, TheGridPictureMatchesEveryPixelsField) {
  cv::Mat m = cv::Mat::zeros(240, 320, CV_8U);
  cv::ellipse(m, {160, 120}, {120, 70}, 20, 0, 360, cv::Scalar(255), cv::FILLED);
  const WindowedOrientationField field(m);
  const cv::Mat exact = render_orientation(field, m.size(), 1);
  const cv::Mat fast = render_orientation(field, m.size());
  ASSERT_EQ(fast.size(), exact.size());
  int far = 0;
  for (int y = 0; y < m.rows; ++y) {
    for (int x = 0; x < m.cols; ++x) {
      const int d = std::abs(exact.at<unsigned char>(y, x) - fast.at<unsigned char>(y, x));
      far += std::min(d, 256 - d) > 6 ? 1 : 0;  // 0 and 255 are the same axis
    }
  }
  EXPECT_LT(far, m.rows * m.cols / 100) << far << " pixels more than 6 levels off";
  EXPECT_THROW((void)render_orientation(field, m.size(), 0), std::invalid_argument);
  EXPECT_EQ(render_orientation(field, {1, 1}).size(), cv::Size(1, 1));
}

TEST(AxialAngleDifference, TreatsOppositeDirectionsAsEqual) {
  EXPECT_NEAR(axial_angle_difference(0.1, 0.1 + kPi), 0.0, 1e-12);
  EXPECT_NEAR(axial_angle_difference(0.0, kPi / 2), kPi / 2, 1e-12);
  EXPECT_NEAR(axial_angle_difference(-kPi / 2 + 0.05, kPi / 2 - 0.05), 0.1, 1e-12);
}

}  // namespace
}  // namespace easel::perception
