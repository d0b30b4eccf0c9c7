#include "easel/sim/brush_view.hpp"

#include <gtest/gtest.h>

#include "easel/perception/brush_tip.hpp"
#include "easel/sim/studio_render.hpp"
#include "test_trajectories.hpp"

namespace easel::sim {
namespace {

TEST(BrushView, TipFromTheStereoHeadIsWithinTwoMillimetresOfTheTruth) {
  const RendererProbe probe = probe_renderer();
  if (!probe.available) GTEST_SKIP() << "no renderer here: " << probe.reason;
  const Scene scene = load_scene(test::default_scene_file());
  const Arm arm = load_arm(scene);
  Renderer r;
  const StudioMeshes studio = add_studio(r, scene, arm, arm.home);
  // Home (brush straight down), tilted towards the head, turned, and rolled sideways in the image;
  // the head looking down by 10 or 25 degrees.
  const auto n = arm.home.size();
  const auto unit = [&](int j, double v) -> Eigen::VectorXd {
    return v * Eigen::VectorXd::Unit(n, j);
  };
  const std::vector<std::pair<Eigen::VectorXd, double>> cases{
      {arm.home, 10.0},
      {arm.home - unit(4, 0.35), 10.0},
      {arm.home + unit(0, 0.4) + unit(4, 0.25), 25.0},
      {arm.home + unit(3, 0.35), 10.0},
      {arm.home + unit(3, -0.3) + unit(0, -0.3), 25.0}};
  for (const auto& [q, elevation] : cases) {
    pose_arm(r, studio, arm, q);
    BrushViewOptions view;
    view.elevation_deg = elevation;
    const StereoHead head = head_facing_brush(arm, q, view);
    const StereoFrames frames = render_stereo(r, head);
    const perception::BrushTip3D tip =
        perception::locate_brush_tip(frames.left.bgr, frames.right.bgr, head.calibration(), {});
    const Eigen::Vector3d truth = tip_in_camera(arm, q, head.left());
    const Eigen::Vector3d found(tip.tip[0], tip.tip[1], tip.tip[2]);
    EXPECT_LE((found - truth).norm() * 1000.0, 2.0)
        << "joints " << q.transpose() << ", elevation " << elevation;
    // The brush axis agrees with the tool frame's z.
    const Eigen::Vector3d axis =
        head.left().pose.linear().transpose() * arm.tool_pose(q).linear().col(2);
    EXPECT_GT(axis.dot(Eigen::Vector3d(tip.axis[0], tip.axis[1], tip.axis[2])),
              std::cos(2.0 * M_PI / 180.0));
  }
  EXPECT_THROW((void)head_facing_brush(arm, Eigen::VectorXd::Zero(2)), std::invalid_argument);
}

}  // namespace
}  // namespace easel::sim
