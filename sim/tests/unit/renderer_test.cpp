#include "easel/sim/renderer.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "easel/sim/shape_mesh.hpp"

namespace easel::sim {
namespace {

// Skips (with the reason) on machines without EGL or a GL driver.
#define EASEL_REQUIRE_RENDERER()                       \
  static const RendererProbe probe = probe_renderer(); \
  if (!probe.available) GTEST_SKIP() << "no renderer here: " << probe.reason

Camera test_camera() {
  Camera c;
  c.intrinsics = {640, 480, 520.0, 530.0, 317.3, 243.9};
  c.pose = look_at({0.9, -0.6, 0.8}, {0.0, 0.0, 0.05});
  return c;
}

// The box's silhouette by the pinhole model: the convex hull of its projected corners.
cv::Mat projected_silhouette(const Camera& cam, const Eigen::Vector3d& size,
                             const Eigen::Isometry3d& pose) {
  std::vector<cv::Point2f> pts;
  const auto& k = cam.intrinsics;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d local(((i & 1) ? 0.5 : -0.5) * size.x(),
                                ((i & 2) ? 0.5 : -0.5) * size.y(),
                                ((i & 4) ? 0.5 : -0.5) * size.z());
    const Eigen::Vector3d c = cam.pose.inverse() * (pose * local);
    pts.emplace_back(static_cast<float>(k.fx * c.x() / c.z() + k.cx),
                     static_cast<float>(k.fy * c.y() / c.z() + k.cy));
  }
  std::vector<cv::Point2f> hull;
  cv::convexHull(pts, hull);
  // Pixel (u, v) is inside when its centre is, as in GL's rasterisation rule.
  cv::Mat mask = cv::Mat::zeros(k.height, k.width, CV_8U);
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      if (cv::pointPolygonTest(hull, cv::Point2f(static_cast<float>(u), static_cast<float>(v)),
                               false) > 0) {
        mask.at<std::uint8_t>(v, u) = 255;
      }
    }
  }
  return mask;
}

TEST(Renderer, BoxSilhouetteMatchesThePinholeProjection) {
  EASEL_REQUIRE_RENDERER();
  Renderer r;
  const Eigen::Vector3d size(0.20, 0.12, 0.08);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, 0.3, 1.0).normalized()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(0.03, -0.02, 0.06);
  r.add_mesh(shape_mesh(BoxShape{size}), {0.8, 0.2, 0.1}, 7, pose);
  const Camera cam = test_camera();
  const RenderResult out = r.render(cam);
  ASSERT_EQ(out.ids.type(), CV_32SC1);
  ASSERT_EQ(out.bgr.size(), cv::Size(640, 480));

  const cv::Mat rendered = out.ids == 7;
  const cv::Mat expected = projected_silhouette(cam, size, pose);
  const double inter = cv::countNonZero(rendered & expected);
  const double uni = cv::countNonZero(rendered | expected);
  ASSERT_GT(cv::countNonZero(expected), 2000) << "the box is in view";
  EXPECT_GT(inter / uni, 0.99);
  cv::Moments mr = cv::moments(rendered, true), me = cv::moments(expected, true);
  EXPECT_NEAR(mr.m10 / mr.m00, me.m10 / me.m00, 0.1) << "no systematic shift in u";
  EXPECT_NEAR(mr.m01 / mr.m00, me.m01 / me.m00, 0.1) << "no systematic shift in v";
  // Every disagreeing pixel lies within 1.5 px of the true outline.
  cv::Mat outline;
  cv::Canny(expected, outline, 50, 150);
  cv::Mat dist;
  cv::distanceTransform(255 - outline, dist, cv::DIST_L2, 3);
  cv::Mat disagree = rendered ^ expected;
  double worst = 0.0;
  for (int y = 0; y < disagree.rows; ++y)
    for (int x = 0; x < disagree.cols; ++x)
      if (disagree.at<std::uint8_t>(y, x) != 0)
        worst = std::max(worst, double(dist.at<float>(y, x)));
  EXPECT_LE(worst, 1.5);
  // Background elsewhere, and the box is lit (not background-coloured, not black).
  EXPECT_EQ(cv::countNonZero((out.ids != 0) & (out.ids != 7)), 0);
  const cv::Scalar inside = cv::mean(out.bgr, rendered);
  EXPECT_GT(inside[2], 80.0);
  EXPECT_LT(inside[0], inside[2]);
}

TEST(Renderer, NearerObjectHidesTheFartherOneAndPosesMove) {
  EASEL_REQUIRE_RENDERER();
  Renderer r;
  Camera cam;
  cam.intrinsics = {320, 240, 300.0, 300.0, 159.5, 119.5};
  cam.pose = Eigen::Isometry3d::Identity();  // looking along +z
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(0.0, 0.0, 2.0);
  Eigen::Isometry3d near = Eigen::Isometry3d::Identity();
  near.translation() = Eigen::Vector3d(0.0, 0.0, 1.0);
  r.add_mesh(shape_mesh(BoxShape{Eigen::Vector3d(1.0, 1.0, 0.1)}), {0, 0, 1}, 1, far);
  const int small =
      r.add_mesh(shape_mesh(BoxShape{Eigen::Vector3d(0.1, 0.1, 0.1)}), {1, 0, 0}, 2, near);
  RenderResult out = r.render(cam);
  EXPECT_EQ(out.ids.at<int>(120, 160), 2);
  EXPECT_EQ(out.ids.at<int>(120, 220), 1);
  // 0.1 m at 0.95 m (its front face) is 31.6 px wide.
  EXPECT_NEAR(cv::countNonZero(out.ids == 2), 31.6 * 31.6, 140.0);
  // Moved right by 0.2 m at 1 m depth: about 60 px right in the image (+u).
  Eigen::Isometry3d moved = near;
  moved.translation().x() = 0.2;
  r.set_pose(small, moved);
  out = r.render(cam);
  cv::Moments m = cv::moments(out.ids == 2, true);
  EXPECT_NEAR(m.m10 / m.m00, 159.5 + 300.0 * 0.2 / 0.95, 3.0);
  r.set_visible(small, false);
  EXPECT_EQ(cv::countNonZero(r.render(cam).ids == 2), 0);
}

TEST(Renderer, BadInputIsAClearError) {
  EASEL_REQUIRE_RENDERER();
  Renderer r;
  const TriangleMesh box = shape_mesh(BoxShape{Eigen::Vector3d(1, 1, 1)});
  EXPECT_THROW(r.add_mesh(box, {0.5, 0.5, 0.5}, 0), std::invalid_argument);
  EXPECT_THROW(r.add_mesh(box, {1.5, 0.5, 0.5}, 1), std::invalid_argument);
  EXPECT_THROW(r.add_mesh(TriangleMesh{}, {0.5, 0.5, 0.5}, 1), std::invalid_argument);
  EXPECT_THROW(r.set_pose(3, Eigen::Isometry3d::Identity()), std::invalid_argument);
  Camera cam;
  cam.intrinsics.fx = 0.0;
  EXPECT_THROW((void)r.render(cam), std::invalid_argument);
  cam = Camera{};
  cam.intrinsics.width = 0;
  EXPECT_THROW((void)r.render(cam), std::invalid_argument);
  RendererOptions o;
  o.ambient = 2.0;
  EXPECT_THROW(Renderer{o}, std::invalid_argument);
}

TEST(Renderer, ProbeSaysWhyWhenUnavailable) {
  const RendererProbe p = probe_renderer();
  if (p.available) {
    EXPECT_FALSE(p.gl_renderer.empty());
    std::cout << "renderer: " << p.gl_renderer << "\n";
  } else {
    // The reason names what to install.
    EXPECT_NE(p.reason.find("libegl"), std::string::npos) << p.reason;
  }
}

}  // namespace
}  // namespace easel::sim
