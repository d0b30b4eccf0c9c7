// The simulator's cameras through the studio's camera interface.
#include "easel/sim/rendered_camera.hpp"

#include <gtest/gtest.h>

#include "easel/sim/shape_mesh.hpp"

namespace easel::sim {
namespace {

TEST(RenderedCamera, RendersThroughTheStudioCameraInterfaceWithExactIntrinsicsAndPose) {
  const RendererProbe probe = probe_renderer();
  if (!probe.available) GTEST_SKIP() << "no renderer here: " << probe.reason;
  auto renderer = std::make_shared<Renderer>();
  Eigen::Isometry3d plate = Eigen::Isometry3d::Identity();
  plate.translation() = Eigen::Vector3d(0.03, 0.0, 0.8);
  renderer->add_mesh(shape_mesh(BoxShape{Eigen::Vector3d(0.1, 0.08, 0.001)}), {0.8, 0.2, 0.2}, 5,
                     plate);
  StereoHead head;
  head.intrinsics = {320, 240, 260.0, 260.0, 159.5, 119.5};
  RenderedStereoCamera stereo(renderer, head);
  robot::StereoCamera& as_stereo = stereo;  // what captures and calibration take
  const robot::StereoFrame f = as_stereo.capture();
  ASSERT_EQ(f.left.image.size(), cv::Size(320, 240));
  ASSERT_EQ(f.left.image.type(), CV_8UC3);
  EXPECT_EQ(f.skew.count(), 0);
  EXPECT_EQ(f.left.taken_at, f.right.taken_at);
  EXPECT_GT(cv::norm(f.left.image, f.right.image, cv::NORM_L1), 0.0) << "two viewpoints";
  // The red plate is in view: more red than green at the left image's centre.
  const cv::Vec3b centre = f.left.image.at<cv::Vec3b>(120, 170);
  EXPECT_GT(centre[2], centre[1] + 40);

  robot::Camera& left = stereo.left();
  EXPECT_EQ(left.describe(), "sim:left");
  ASSERT_TRUE(left.intrinsics().has_value());
  EXPECT_EQ(left.intrinsics()->camera_matrix(0, 0), 260.0);
  EXPECT_EQ(left.intrinsics()->camera_matrix(1, 2), 119.5);
  ASSERT_TRUE(left.pose().has_value());
  EXPECT_LT((stereo.right().pose()->translation() - left.pose()->translation()).norm() - 0.06,
            1e-12);
  EXPECT_EQ(left.capture().index, 1U) << "frames are counted";
  EXPECT_THROW(RenderedCamera(nullptr, head.left()), std::invalid_argument);
}

}  // namespace
}  // namespace easel::sim
