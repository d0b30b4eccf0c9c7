#include "easel/sim/ik.hpp"

#include <gtest/gtest.h>

#include <random>

#include "easel/sim/arm.hpp"
#include "easel/sim/reachability.hpp"
#include "test_trajectories.hpp"

namespace easel::sim {
namespace {

class IkTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new Scene(load_scene(test::default_scene_file()));
    arm_ = new Arm(load_arm(*scene_));
  }
  static void TearDownTestSuite() {
    delete arm_;
    delete scene_;
  }
  static Scene* scene_;
  static Arm* arm_;
};
Scene* IkTest::scene_ = nullptr;
Arm* IkTest::arm_ = nullptr;

TEST_F(IkTest, ReachesPosesTheArmCanTake) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  const Eigen::VectorXd lo = arm_->chain.lower_limits(), hi = arm_->chain.upper_limits();
  for (int trial = 0; trial < 30; ++trial) {
    Eigen::VectorXd q = arm_->home;
    for (int i = 0; i < q.size(); ++i)
      q[i] = std::clamp(q[i] + u(rng), lo[i], hi[i]);
    const Eigen::Isometry3d pose = arm_->chain.forward(q);
    const IkTarget target{pose.translation(), pose.linear().col(2)};
    const IkResult r = solve_ik(arm_->chain, target, arm_->home);
    EXPECT_TRUE(r.converged) << "trial " << trial << " error " << r.position_error_m;
    const Eigen::Isometry3d reached = arm_->chain.forward(r.q);
    EXPECT_LT((reached.translation() - target.position).norm(), 2e-5) << trial;
    EXPECT_GT(reached.linear().col(2).dot(target.tool_axis), std::cos(2e-4)) << trial;
    EXPECT_TRUE((r.q.array() >= lo.array()).all() && (r.q.array() <= hi.array()).all()) << trial;
  }
}

TEST_F(IkTest, LimitsAreRespectedWhenTheTargetNeedsMore) {
  // Tighten the elbow so that a target near the shoulder needs more bend than it allows.
  RobotModel model = arm_->model;
  model.joints[static_cast<std::size_t>(model.joint_index("elbow_pitch"))].limits = {-0.2, 0.2, 2.0,
                                                                                     100.0};
  const KinematicChain tight(model, scene_->arm.base_link, scene_->arm.tool_link);
  const Eigen::Isometry3d home = arm_->chain.forward(arm_->home);  // needs elbow 1.4 rad from above
  Eigen::VectorXd seed = arm_->home;
  seed[2] = 0.0;
  const IkResult r = solve_ik(
      tight, {home.translation() - Eigen::Vector3d(0.3, 0, 0.15), home.linear().col(2)}, seed);
  EXPECT_FALSE(r.converged);
  EXPECT_GT(r.position_error_m, 0.01);
  EXPECT_GE(r.q[2], -0.2 - 1e-12);
  EXPECT_LE(r.q[2], 0.2 + 1e-12);
  EXPECT_TRUE((r.q.array() >= tight.lower_limits().array()).all());
  EXPECT_TRUE((r.q.array() <= tight.upper_limits().array()).all());
}

TEST_F(IkTest, BadArgumentsAreErrors) {
  EXPECT_THROW((void)solve_ik(arm_->chain, {}, Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW((void)solve_ik(arm_->chain, {Eigen::Vector3d(0.4, 0, 0.1), Eigen::Vector3d::Zero()},
                              arm_->home),
               std::invalid_argument);
}

TEST_F(IkTest, WholeDefaultCanvasIsReachableWithTheBrushAlongTheNormal) {
  const auto t = test::stroke_grid(scene_->canvas.width_mm, scene_->canvas.height_mm, 5, 6, 40.0);
  const ReachabilityReport report = check_reachability(t, *scene_, *arm_);
  EXPECT_TRUE(report.ok()) << report.summary();
  // Corners too, where the arm is most stretched or folded.
  planning::Trajectory corners;
  corners.canvas_width_mm = scene_->canvas.width_mm;
  corners.canvas_height_mm = scene_->canvas.height_mm;
  const double w = scene_->canvas.width_mm, h = scene_->canvas.height_mm;
  corners.motions.push_back(
      {planning::MotionKind::paint, {{0, 0, -1}, {w, 0, -1}, {w, h, -1}, {0, h, -1}}, 50, 0, 0});
  EXPECT_TRUE(check_reachability(corners, *scene_, *arm_).ok());
}

TEST_F(IkTest, CanvasOutOfReachListsTheStrokes) {
  Scene far = *scene_;
  far.canvas.pose.translation().x() += 2.0;
  const auto t = test::stroke_grid(far.canvas.width_mm, far.canvas.height_mm, 2, 3, 30.0);
  const ReachabilityReport report = check_reachability(t, far, *arm_);
  EXPECT_FALSE(report.ok());
  EXPECT_EQ(report.unreachable_strokes, (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_NE(report.summary().find("6 unreachable strokes (0-5)"), std::string::npos)
      << report.summary();

  // Half out of reach: only the strokes on the far rows are listed.
  Scene half = *scene_;
  half.canvas.pose.translation().x() +=
      0.35;  // the top rows (far from the arm) leave its workspace
  const auto rows = test::stroke_grid(half.canvas.width_mm, half.canvas.height_mm, 4, 1, 20.0);
  const ReachabilityReport partial = check_reachability(rows, half, *arm_);
  ASSERT_FALSE(partial.ok());
  EXPECT_FALSE(partial.unreachable_strokes.empty());
  EXPECT_LT(partial.unreachable_strokes.size(), 4u);
  EXPECT_EQ(partial.unreachable_strokes.front(), 0);  // row 0 is the top, farthest from the arm
}

TEST_F(IkTest, PotsOutOfReachAreListed) {
  Scene moved = *scene_;
  moved.paint_pots[0].position_m.x() = 3.0;
  const auto t =
      test::stroke_grid(moved.canvas.width_mm, moved.canvas.height_mm, 1, 1, 20.0, 1.0, 0);
  const ReachabilityReport report = check_reachability(t, moved, *arm_);
  EXPECT_EQ(report.unreachable_pots, std::vector<int>{0});
  EXPECT_TRUE(report.unreachable_strokes.empty());
}

TEST(ReachabilitySummary, IsOneShortLineWhateverTheCount) {
  ReachabilityReport r;
  for (int k = 0; k < 1620; ++k)
    if (k != 7 && k != 500) r.unreachable_strokes.push_back(k);
  r.points.push_back({0, 0, 0, 0.1});
  EXPECT_EQ(r.summary(), "1618 unreachable strokes (0-6, 8-499, 501-1619)");
  r.unreachable_strokes.clear();
  for (int k = 0; k < 40; k += 2)
    r.unreachable_strokes.push_back(k);
  r.unreachable_pots = {2, 3};
  const std::string s = r.summary();
  EXPECT_EQ(s,
            "20 unreachable strokes (0, 2, 4, 6, 8, 10, 12, 14, … and 12 more ranges); pots: 2-3");
  EXPECT_LT(s.size(), 120U);
}

TEST_F(IkTest, TheWorkspaceIsCheckedWithoutAPlan) {
  EXPECT_TRUE(check_workspace(*scene_, *arm_).ok()) << check_workspace(*scene_, *arm_).summary();
  Scene half = *scene_;
  half.canvas.pose.translation().x() += 0.35;  // the far corners leave the arm's workspace
  const ReachabilityReport partial = check_workspace(half, *arm_);
  ASSERT_FALSE(partial.ok());
  EXPECT_LT(partial.unreachable_strokes.size(), 4U) << "some corners stay in reach";
  Scene moved = *scene_;
  moved.paint_pots[0].position_m.x() = 3.0;
  const ReachabilityReport pots = check_workspace(moved, *arm_);
  EXPECT_EQ(pots.unreachable_pots, std::vector<int>{moved.paint_pots[0].colour});
  EXPECT_TRUE(pots.unreachable_strokes.empty());
}

}  // namespace
}  // namespace easel::sim
