// Stroke meshes against the paint model's own shape — the union of discs along the path, drawn by
// OpenCV's circle rasteriser — not against numbers of our own.

#include "../../src/stroke_ribbon.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace easel::sim::detail {
namespace {

constexpr double kPxPerMm = 20.0;  // 0.05 mm pixels
const cv::Size kGrid(2400, 1200);  // 120 × 60 mm

double triangle_area_mm2(const TriangleMesh& m, const Eigen::Vector3i& t) {
  const Eigen::Vector3d a = m.vertices[static_cast<std::size_t>(t[0])] * 1000.0;
  const Eigen::Vector3d ab = m.vertices[static_cast<std::size_t>(t[1])] * 1000.0 - a;
  const Eigen::Vector3d ac = m.vertices[static_cast<std::size_t>(t[2])] * 1000.0 - a;
  return 0.5 * ab.cross(ac).norm();
}

cv::Mat rasterise(const TriangleMesh& m) {
  cv::Mat out = cv::Mat::zeros(kGrid, CV_8U);
  for (const auto& t : m.triangles) {
    std::vector<cv::Point> poly;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& v = m.vertices[static_cast<std::size_t>(t[k])];
      poly.emplace_back(static_cast<int>(std::lround(v.x() * 1000.0 * kPxPerMm)),
                        static_cast<int>(std::lround(v.y() * 1000.0 * kPxPerMm)));
    }
    cv::fillConvexPoly(out, poly, cv::Scalar(255));
  }
  return out;
}

// What the paint model lays: a disc of the width at every point, densely along the path.
cv::Mat discs_along(const std::vector<planning::ToolPoint>& path, double width_mm) {
  cv::Mat out = cv::Mat::zeros(kGrid, CV_8U);
  const int radius = static_cast<int>(std::lround(0.5 * width_mm * kPxPerMm));
  auto disc = [&](double x, double y) {
    cv::circle(
        out,
        {static_cast<int>(std::lround(x * kPxPerMm)), static_cast<int>(std::lround(y * kPxPerMm))},
        radius, cv::Scalar(255), cv::FILLED);
  };
  disc(path.front().x_mm, path.front().y_mm);
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double dx = path[i].x_mm - path[i - 1].x_mm;
    const double dy = path[i].y_mm - path[i - 1].y_mm;
    const int steps = std::max(1, static_cast<int>(std::hypot(dx, dy) * kPxPerMm));
    for (int k = 1; k <= steps; ++k)
      disc(path[i - 1].x_mm + dx * k / steps, path[i - 1].y_mm + dy * k / steps);
  }
  return out;
}

double iou(const cv::Mat& a, const cv::Mat& b) {
  return static_cast<double>(cv::countNonZero(a & b)) / cv::countNonZero(a | b);
}

void expect_no_zero_area_triangles(const TriangleMesh& m) {
  ASSERT_FALSE(m.triangles.empty());
  for (const auto& t : m.triangles)
    EXPECT_GT(triangle_area_mm2(m, t), 1e-6);
}

TEST(StrokeRibbon, ADabIsADiscEvenWhenItsDwellLeftTwoAlmostEqualPoints) {
  // The 0.05 s dwell of a dab: the contact point drifts by a few µm between physics steps.
  const std::vector<planning::ToolPoint> dab = {{50.0, 30.0, 0.0}, {50.003, 30.001, 0.0}};
  const TriangleMesh m = stroke_ribbon(dab, 6.0, 0.3, 0.05);
  expect_no_zero_area_triangles(m);
  EXPECT_GT(iou(rasterise(m), discs_along(dab, 6.0)), 0.97);
  double area = 0.0;
  for (const auto& t : m.triangles)
    area += triangle_area_mm2(m, t);
  EXPECT_NEAR(area, M_PI * 9.0, 0.03 * M_PI * 9.0);
  EXPECT_NEAR(m.vertices.front().z(), -0.0003, 1e-9) << "lifted above the canvas";
}

TEST(StrokeRibbon, AStrokeIsTheDiscsSweptAlongItWithRoundEnds) {
  const std::vector<planning::ToolPoint> straight = {{10.0, 30.0, 0.0}, {110.0, 30.0, 0.0}};
  const TriangleMesh m = stroke_ribbon(straight, 6.0, 0.3, 0.05);
  expect_no_zero_area_triangles(m);
  EXPECT_NEAR(m.min_corner().x(), 0.007, 1e-4) << "the cap reaches half a width past the start";
  EXPECT_NEAR(m.max_corner().x(), 0.113, 1e-4);
  EXPECT_GT(iou(rasterise(m), discs_along(straight, 6.0)), 0.98);

  std::vector<planning::ToolPoint> curve;
  for (int i = 0; i <= 200; ++i) {
    const double t = i / 200.0;
    curve.push_back({10.0 + 100.0 * t, 30.0 + 15.0 * std::sin(2.0 * M_PI * t), 0.0});
  }
  const TriangleMesh c = stroke_ribbon(curve, 4.0, 0.3, 0.05);
  expect_no_zero_area_triangles(c);
  EXPECT_GT(iou(rasterise(c), discs_along(curve, 4.0)), 0.97);
}

TEST(StrokeRibbon, DwellsAtTheEndsAndRepeatedPointsLeaveNoSlivers) {
  std::vector<planning::ToolPoint> path;
  for (int i = 0; i < 10; ++i)
    path.push_back({20.0 + 1e-4 * i, 20.0, 0.0});  // settling
  for (int i = 0; i <= 30; ++i)
    path.push_back({20.0 + i, 20.0 + 0.2 * i, 0.0});
  for (int i = 0; i < 10; ++i)
    path.push_back(path.back());  // dwell before lifting
  const TriangleMesh m = stroke_ribbon(path, 5.0, 0.3, 0.05);
  expect_no_zero_area_triangles(m);
  EXPECT_GT(iou(rasterise(m), discs_along(path, 5.0)), 0.97);
  // A reversal: out and back along the same line.
  const std::vector<planning::ToolPoint> back = {
      {20.0, 40.0, 0.0}, {60.0, 40.0, 0.0}, {30.0, 40.0, 0.0}};
  const TriangleMesh r = stroke_ribbon(back, 5.0, 0.3, 0.05);
  expect_no_zero_area_triangles(r);
  EXPECT_GT(iou(rasterise(r), discs_along(back, 5.0)), 0.95);
}

TEST(StrokeRibbon, AFootprintThatGrowsAndShrinksIsFollowed) {
  // The brush presses in at the start and lifts at the end: radius 1 → 3 → 1 mm over 80 mm.
  std::vector<Footprint> path;
  cv::Mat reference = cv::Mat::zeros(kGrid, CV_8U);
  for (int i = 0; i <= 800; ++i) {
    const double t = i / 800.0;
    const Footprint f{20.0 + 80.0 * t, 30.0, 1.0 + 2.0 * std::sin(M_PI * t)};
    path.push_back(f);
    cv::circle(reference,
               {static_cast<int>(std::lround(f.x_mm * kPxPerMm)),
                static_cast<int>(std::lround(f.y_mm * kPxPerMm))},
               static_cast<int>(std::lround(f.radius_mm * kPxPerMm)), cv::Scalar(255), cv::FILLED);
  }
  const TriangleMesh m = stroke_mesh(path, 0.3, 0.05);
  expect_no_zero_area_triangles(m);
  EXPECT_GT(iou(rasterise(m), reference), 0.97);
  EXPECT_LT(simplify_footprints(path, 0.05).size(), 60U) << "simplified, radius included";
}

TEST(StrokeRibbon, SimplifyingKeepsTheEndsAndDropsWhatLiesOnTheLine) {
  std::vector<planning::ToolPoint> line;
  for (int i = 0; i <= 100; ++i)
    line.push_back({i * 0.5, 10.0, 0.0});
  const auto simple = simplify_polyline(line, 0.05);
  ASSERT_EQ(simple.size(), 2U);
  EXPECT_DOUBLE_EQ(simple.front().x_mm, 0.0);
  EXPECT_DOUBLE_EQ(simple.back().x_mm, 50.0);
}

}  // namespace
}  // namespace easel::sim::detail
