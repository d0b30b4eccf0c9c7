#include "easel/sim/kinematics.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "easel/testing/test_support.hpp"
#include "test_robots.hpp"

namespace easel::sim {
namespace {

class KinematicsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::create_directories(dir_ / "meshes");
    std::ofstream(dir_ / "meshes" / "part.obj") << "v 0 0 0\nv 0.2 0 0\nv 0 0.2 0.4\nf 1 2 3\n";
    model_ = parse_robot_model(test::three_joint_urdf(), dir_.path());
  }
  testing::ScratchDir dir_;
  RobotModel model_;
};

Eigen::Isometry3d xyz_rpy(double x, double y, double z, double r, double p, double w) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  t.linear() = (Eigen::AngleAxisd(w, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return t;
}

TEST_F(KinematicsTest, ChainFoldsFixedJointsAndMatchesHandComposition) {
  const KinematicChain chain(model_, "base", "tip");
  ASSERT_EQ(chain.dof(), 3);
  EXPECT_EQ(chain.joints()[2].name, "j3");
  const Eigen::VectorXd q = Eigen::Vector3d(0.7, -0.4, 0.05);
  // Written out from the URDF text in test_robots.hpp.
  const Eigen::Isometry3d expected =
      xyz_rpy(0, 0, 0.1, 0, 0, 0) * Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
      xyz_rpy(0, 0, 0.4, 0, 0.3, 0) * Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitY()) *
      xyz_rpy(0.3, 0, 0, 0.1, 0, 0) * Eigen::Translation3d(0.05, 0, 0) *
      xyz_rpy(0.05, 0, 0, 0, 0, EIGEN_PI / 2);
  EXPECT_TRUE(chain.forward(q).isApprox(expected, 1e-12));
  const auto poses =
      link_poses(model_, {0.7, -0.4, 0.05, 0.0});  // joints in name order j1 j2 j3 tip_joint
  EXPECT_TRUE(poses[static_cast<std::size_t>(model_.link_index("tip"))].isApprox(expected, 1e-12));
  EXPECT_THROW((void)chain.forward(Eigen::VectorXd::Zero(2)), std::invalid_argument);
  EXPECT_THROW((void)link_poses(model_, {0.0}), std::invalid_argument);
}

TEST_F(KinematicsTest, JacobianMatchesFiniteDifferences) {
  const KinematicChain chain(model_, "base", "tip");
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd q(3);
    q << u(rng), u(rng), 0.05 * (u(rng) + 1.0);
    const auto jac = chain.jacobian(q);
    const double h = 1e-6;
    for (int i = 0; i < 3; ++i) {
      Eigen::VectorXd qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Eigen::Vector3d dp =
          (chain.forward(qp).translation() - chain.forward(qm).translation()) / (2.0 * h);
      EXPECT_TRUE(dp.isApprox(jac.block<3, 1>(0, i), 1e-6)) << "joint " << i;
      const Eigen::Matrix3d dr =
          (chain.forward(qp).linear() - chain.forward(qm).linear()) / (2.0 * h);
      const Eigen::Matrix3d omega_hat = dr * chain.forward(q).linear().transpose();
      const Eigen::Vector3d omega(omega_hat(2, 1), omega_hat(0, 2), omega_hat(1, 0));
      EXPECT_TRUE(omega.isApprox(jac.block<3, 1>(3, i), 1e-5) ||
                  (omega.norm() < 1e-9 && jac.block<3, 1>(3, i).norm() < 1e-9))
          << "joint " << i;
    }
  }
}

TEST_F(KinematicsTest, UnrelatedLinksAreAnError) {
  EXPECT_THROW(KinematicChain(model_, "tip", "base"), std::invalid_argument);
  EXPECT_THROW(KinematicChain(model_, "base", "nowhere"), std::invalid_argument);
}

}  // namespace
}  // namespace easel::sim
