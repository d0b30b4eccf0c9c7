#include "easel/sim/stereo_head.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "easel/sim/shape_mesh.hpp"
#include "easel/sim/studio_render.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::sim {
namespace {

TEST(StereoHead, CalibrationIsTheIdealRectifiedPairAndRoundTrips) {
  StereoHead head;
  head.intrinsics = {640, 480, 520.0, 520.0, 319.5, 239.5};
  head.baseline_m = 0.08;
  const auto c = head.calibration();
  EXPECT_NEAR(c.baseline(), 0.08, 1e-12);
  EXPECT_NEAR(c.rectified_focal_length(), 520.0, 1e-6);
  EXPECT_NEAR(c.T.at<double>(0), -0.08, 1e-12);
  const auto back = perception::parse_stereo_calibration(perception::format_stereo_calibration(c));
  EXPECT_EQ(back.image_size, cv::Size(640, 480));
  EXPECT_LT(cv::norm(back.Q, c.Q), 1e-9);
  // The right camera sits baseline to the left camera's +x.
  head.left_pose = look_at({0.3, -0.5, 0.9}, {0.4, 0.0, 0.0});
  const Eigen::Vector3d offset = head.left().pose.inverse() * head.right().pose.translation();
  EXPECT_LT((offset - Eigen::Vector3d(0.08, 0.0, 0.0)).norm(), 1e-12);
  head.baseline_m = 0.0;
  EXPECT_THROW((void)head.calibration(), std::invalid_argument);
}

TEST(StereoHead, DisparityOfARenderedPlateIsFocalTimesBaselineOverDepth) {
  const RendererProbe probe = probe_renderer();
  if (!probe.available) GTEST_SKIP() << "no renderer here: " << probe.reason;
  Renderer r;
  StereoHead head;
  head.baseline_m = 0.06;
  head.left_pose = Eigen::Isometry3d::Identity();  // looking along world +z
  // A thin plate facing the cameras at depth 0.8 m (front face), in the middle of the pair.
  Eigen::Isometry3d plate = Eigen::Isometry3d::Identity();
  plate.translation() = Eigen::Vector3d(0.03, 0.0, 0.8 + 0.0005);
  r.add_mesh(shape_mesh(BoxShape{Eigen::Vector3d(0.1, 0.08, 0.001)}), {0.3, 0.6, 0.3}, 5, plate);
  const StereoFrames f = render_stereo(r, head);
  const cv::Moments ml = cv::moments(f.left.ids == 5, true);
  const cv::Moments mr = cv::moments(f.right.ids == 5, true);
  ASSERT_GT(ml.m00, 1000.0);
  ASSERT_GT(mr.m00, 1000.0);
  const double disparity = ml.m10 / ml.m00 - mr.m10 / mr.m00;
  EXPECT_NEAR(disparity, 520.0 * 0.06 / 0.8, 0.15);
  EXPECT_NEAR(ml.m01 / ml.m00, mr.m01 / mr.m00, 0.05) << "rows agree: the pair is rectified";
}

}  // namespace
}  // namespace easel::sim

namespace easel::sim {
namespace {

TEST(StereoHead, StudioWithAnObjectGivesInputPairBackgroundPairTruthMaskAndCalibration) {
  const RendererProbe probe = probe_renderer();
  if (!probe.available) GTEST_SKIP() << "no renderer here: " << probe.reason;
  const Scene scene = load_scene(easel::testing::source_dir() / "assets/studio/scene.json");
  const Arm arm = load_arm(scene);
  Renderer r;
  const StudioMeshes studio = add_studio(r, scene, arm, arm.home);
  EXPECT_EQ(r.mesh_count(),
            static_cast<int>(studio.arm.size()) + 3 + static_cast<int>(scene.paint_pots.size()));
  // An object on the table beside the canvas, and the head looking at it from the front.
  const Eigen::Vector3d object_at(0.55, -0.05, 0.0);
  Eigen::Isometry3d object = Eigen::Isometry3d::Identity();
  object.translation() = object_at + Eigen::Vector3d(0.0, 0.0, 0.06);
  const std::uint32_t object_id = studio.last_id + 1;
  const int handle =
      r.add_mesh(shape_mesh(CylinderShape{0.04, 0.12}), {0.7, 0.35, 0.2}, object_id, object);
  StereoHead head;
  head.left_pose =
      look_at(object_at + Eigen::Vector3d(-0.7, 0.0, 0.35) - Eigen::Vector3d(0, 0.03, 0),
              object_at + Eigen::Vector3d(0.0, -0.03, 0.06));
  const StereoFrames with = render_stereo(r, head);
  r.set_visible(handle, false);
  const StereoFrames without = render_stereo(r, head);

  const cv::Mat truth = with.left.ids == static_cast<int>(object_id);
  EXPECT_GT(cv::countNonZero(truth), 3000);
  EXPECT_EQ(cv::countNonZero(without.left.ids == static_cast<int>(object_id)), 0);
  // Without shadows the background pair differs from the input pair only on the object.
  cv::Mat diff;
  cv::absdiff(with.left.bgr, without.left.bgr, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(cv::countNonZero((diff > 0) & ~truth), 0);
  EXPECT_GT(cv::countNonZero(with.left.ids == static_cast<int>(studio.table)), 10000);

  // The calibration file the stereo stage reads.
  const easel::testing::ScratchDir dir("easel-stereo-head");
  perception::write_stereo_calibration(dir / "calibration.yml", head.calibration());
  const auto back = perception::read_stereo_calibration(dir / "calibration.yml");
  EXPECT_EQ(back.image_size, cv::Size(head.intrinsics.width, head.intrinsics.height));
  EXPECT_NEAR(back.baseline(), head.baseline_m, 1e-12);
}

}  // namespace
}  // namespace easel::sim
