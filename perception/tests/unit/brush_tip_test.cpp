#include "easel/perception/brush_tip.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace easel::perception {
namespace {

const cv::Scalar kWoodBgr(0.22 * 255, 0.42 * 255, 0.62 * 255);

// A handle as a thick segment from a to b with a shading ramp across it (the chromaticity stays).
void draw_handle(cv::Mat& img, cv::Point2d a, cv::Point2d b, double width_px) {
  const int shift = 4;
  const auto fixed = [&](cv::Point2d p) {
    return cv::Point(static_cast<int>(std::lround(p.x * 16)),
                     static_cast<int>(std::lround(p.y * 16)));
  };
  for (int k = 0; k < 3; ++k) {
    const double shade = 1.0 - 0.25 * k;
    cv::line(img, fixed(a), fixed(b), kWoodBgr * shade,
             static_cast<int>(std::lround(width_px * (1.0 - 0.3 * k))), cv::LINE_AA, shift);
  }
}

StereoCalibration ideal_pair(double f, double baseline) {
  StereoCalibration c;
  c.image_size = {640, 480};
  c.M1 = (cv::Mat_<double>(3, 3) << f, 0, 319.5, 0, f, 239.5, 0, 0, 1);
  c.M2 = c.M1.clone();
  c.D1 = cv::Mat::zeros(1, 5, CV_64F);
  c.D2 = c.D1.clone();
  c.R = cv::Mat::eye(3, 3, CV_64F);
  c.T = (cv::Mat_<double>(3, 1) << -baseline, 0, 0);
  compute_rectification(c);
  return c;
}

cv::Point2d project(const cv::Vec3d& X, double f, double dx) {
  return {f * (X[0] - dx) / X[2] + 319.5, f * X[1] / X[2] + 239.5};
}

TEST(BrushTip, PcaAxisAndLowerEndOfATiltedHandle) {
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(200, 205, 210));
  const cv::Point2d top(300, 80), bottom(360, 330);
  draw_handle(img, top, bottom, 14.0);
  // A grey arm part and bristles of another colour touch it; neither is handle-coloured.
  cv::rectangle(img, cv::Rect(270, 40, 60, 40), cv::Scalar(60, 60, 65), -1);
  cv::line(img, bottom, bottom + cv::Point2d(12, 50), cv::Scalar(180, 205, 215), 8);
  const BrushHandle2D h = detect_brush_handle(img, {});
  const cv::Vec2d truth = cv::normalize(cv::Vec2d(bottom.x - top.x, bottom.y - top.y));
  EXPECT_GT(h.axis.dot(truth), std::cos(0.5 * CV_PI / 180.0));
  // The end on the axis, half the line's round cap beyond the segment's end point at most.
  EXPECT_LT(cv::norm(h.end_px - (bottom + cv::Point2d(truth[0], truth[1]) * 7.0)), 1.5);
  EXPECT_NEAR(h.width_px, 14.0 * 4.0 / std::sqrt(12.0), 3.0);
  // Pointing up instead: the other end.
  BrushTipOptions up;
  up.pointing_hint = {0.0, -1.0};
  EXPECT_LT(detect_brush_handle(img, up).axis.dot(truth), -0.99);
  EXPECT_LT(cv::norm(brush_tip_px(h, 20.0) - (h.end_px + cv::Point2d(h.axis[0], h.axis[1]) * 20.0)),
            1e-9);
}

TEST(BrushTip, StereoTriangulatesTheTipAlongTheAxis) {
  const double f = 520.0, b = 0.06;
  const StereoCalibration c = ideal_pair(f, b);
  // A 120 mm handle, 6 mm radius, pointing down and away; its end 25 mm above the tip.
  const cv::Vec3d start(0.01, -0.08, 0.40), dir = cv::normalize(cv::Vec3d(0.15, 1.0, 0.2));
  const cv::Vec3d end = start + dir * 0.12, tip = end + dir * 0.025;
  cv::Mat views[2];
  for (int v = 0; v < 2; ++v) {
    views[v] = cv::Mat(480, 640, CV_8UC3, cv::Scalar(200, 205, 210));
    const double dx = v == 0 ? 0.0 : b;
    // The line's round caps stand for the handle's end faces: shorten by the radius.
    const cv::Vec3d s = start + dir * 0.006, e = end - dir * 0.006;
    draw_handle(views[v], project(s, f, dx), project(e, f, dx), f * 0.012 / end[2]);
  }
  const BrushTip3D t = locate_brush_tip(views[0], views[1], c, {});
  EXPECT_LT(cv::norm(t.axis - dir), 0.03);
  EXPECT_LT(cv::norm(t.tip - tip) * 1000.0, 2.0) << t.tip << " vs " << tip;
}

TEST(BrushTip, NoHandleIsAClearError) {
  const cv::Mat grey(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  EXPECT_THAT([&] { (void)detect_brush_handle(grey, {}); },
              ::testing::ThrowsMessage<BrushNotFound>(::testing::HasSubstr("no brush handle")));
  BrushTipOptions bad;
  bad.pointing_hint = {0.0, 0.0};
  EXPECT_THAT(
      [&] { (void)detect_brush_handle(grey, bad); },
      ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("pointing_hint")));
  EXPECT_THROW((void)locate_brush_tip(grey, cv::Mat(240, 320, CV_8UC3), ideal_pair(500, 0.06), {}),
               std::invalid_argument);
}

}  // namespace
}  // namespace easel::perception
