#include "easel/robot/calibration.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>
#include <stdexcept>

namespace easel::robot {
namespace {

Eigen::Matrix3d some_rotation(double a, double b, double c) {
  return (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(b, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(c, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

TEST(CanvasCalibration, RecoversFrameFromThreeCorners) {
  const Eigen::Matrix3d r = some_rotation(0.4, -0.2, 2.9);
  const Eigen::Vector3d origin(420.0, -80.0, 35.0);
  CornerTouches t{origin, origin + 300.0 * r.col(0), origin + 200.0 * r.col(1)};
  const auto report = calibrate_canvas(t);
  EXPECT_NEAR((report.calibration.axes - r).norm(), 0.0, 1e-9);
  EXPECT_NEAR(report.width_mm, 300.0, 1e-9);
  EXPECT_NEAR(report.height_mm, 200.0, 1e-9);
  EXPECT_NEAR(report.calibration.axes.determinant(), 1.0, 1e-12);
  // The bottom-right corner lands where the geometry says; z > 0 is on the brush side (against
  // axes.col(2)).
  const Eigen::Vector3d br = report.calibration.to_base(300.0, 200.0, 0.0);
  EXPECT_NEAR((br - (origin + 300.0 * r.col(0) + 200.0 * r.col(1))).norm(), 0.0, 1e-9);
  const Eigen::Vector3d above = report.calibration.to_base(0.0, 0.0, 10.0);
  EXPECT_NEAR((above - origin).dot(r.col(2)), -10.0, 1e-9);
}

TEST(CanvasCalibration, RoundTripsPoints) {
  const auto report = calibrate_canvas({{100, 0, 0}, {100, 250, 5}, {300, 0, 0}});
  const Eigen::Vector3d p(12.5, 80.0, -0.7);
  const Eigen::Vector3d back =
      report.calibration.to_canvas(report.calibration.to_base(p.x(), p.y(), p.z()));
  EXPECT_NEAR((back - p).norm(), 0.0, 1e-9);
}

TEST(CanvasCalibration, OrthogonalisesSlightlySkewedTouches) {
  // A touch 2 mm off square on a 200 mm edge: accepted, y made orthogonal to the trusted top edge.
  const auto report = calibrate_canvas({{0, 0, 0}, {300, 0, 0}, {2, 200, 0}});
  EXPECT_NEAR(report.calibration.axes.col(0).dot(report.calibration.axes.col(1)), 0.0, 1e-12);
  EXPECT_GT(report.skew_deg, 0.5);
  EXPECT_LT(report.skew_deg, 0.6);
}

TEST(CanvasCalibration, RejectsBadTouchesWithReasons) {
  try {
    (void)calibrate_canvas({{0, 0, 0}, {1, 0, 0}, {0, 200, 0}});
    FAIL() << "coincident corners accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("top_right"), std::string::npos);
  }
  try {
    (void)calibrate_canvas({{0, 0, 0}, {300, 0, 0}, {100, 100, 0}});
    FAIL() << "45 degree skew accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("square"), std::string::npos);
  }
  EXPECT_THROW((void)calibrate_canvas({{0, 0, 0}, {300, 0, 0}, {600, 0, 0}}),
               std::invalid_argument);
}

TEST(BrushTipCalibration, RecoversOffsetAndPivotFromNoisyPoses) {
  const Eigen::Vector3d tip(3.0, -2.0, 175.0);
  const Eigen::Vector3d pivot(450.0, 120.0, 30.0);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<FlangePose> poses;
  for (int i = 0; i < 8; ++i) {
    FlangePose p;
    p.rotation = some_rotation(0.3 * i, 0.25 * std::sin(i), 3.1 + 0.2 * std::cos(1.7 * i));
    p.position_mm = pivot - p.rotation * tip + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    poses.push_back(p);
  }
  const auto report = calibrate_brush_tip(poses);
  EXPECT_LT((report.tip.offset_mm - tip).norm(), 0.5);
  EXPECT_LT((report.pivot_mm - pivot).norm(), 0.5);
  EXPECT_LT(report.rms_residual_mm, 0.3);
}

TEST(BrushTipCalibration, RejectsTooFewOrTooSimilarPoses) {
  EXPECT_THROW((void)calibrate_brush_tip({FlangePose{}, FlangePose{}}), std::invalid_argument);
  std::vector<FlangePose> same_axis;
  for (int i = 0; i < 5; ++i) {
    FlangePose p;
    p.rotation = Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    p.position_mm = Eigen::Vector3d(100, 0, 0) - p.rotation * Eigen::Vector3d(0, 0, 150);
    same_axis.push_back(p);
  }
  EXPECT_THROW((void)calibrate_brush_tip(same_axis), std::invalid_argument);
}

}  // namespace
}  // namespace easel::robot
