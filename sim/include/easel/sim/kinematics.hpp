#pragma once
// Forward kinematics and Jacobians of a serial chain cut out of a robot tree.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "easel/sim/robot_model.hpp"

namespace easel::sim {

struct ChainJoint {
  std::string name;
  JointType type = JointType::revolute;  ///< never fixed: fixed joints are folded into `origin`
  Eigen::Isometry3d origin =
      Eigen::Isometry3d::Identity();                ///< this joint's frame in the previous one's
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit, in this joint's frame
  JointLimits limits;
  int model_joint = -1;  ///< index into RobotModel::joints
  int child_link = -1;   ///< index into RobotModel::links of the link this joint moves
};

/// The movable joints from `base_link` to `tip_link`, with the fixed transforms between them folded
/// in.
class KinematicChain {
 public:
  /// Throws std::invalid_argument when a link is missing or `tip_link` does not descend from
  /// `base_link`.
  KinematicChain(const RobotModel& model, const std::string& base_link,
                 const std::string& tip_link);

  [[nodiscard]] int dof() const { return static_cast<int>(joints_.size()); }
  [[nodiscard]] const std::vector<ChainJoint>& joints() const { return joints_; }
  [[nodiscard]] const std::string& base_link() const { return base_link_; }
  [[nodiscard]] const std::string& tip_link() const { return tip_link_; }
  /// The tip frame in the frame of the last movable joint (or of the base when there is none).
  [[nodiscard]] const Eigen::Isometry3d& tip_offset() const { return tip_offset_; }
  /// Appends a fixed offset to the tip (a tool centre point on a flange).
  void append_tip_offset(const Eigen::Isometry3d& offset) { tip_offset_ = tip_offset_ * offset; }

  [[nodiscard]] Eigen::VectorXd lower_limits() const;
  [[nodiscard]] Eigen::VectorXd upper_limits() const;
  /// Every joint prismatic (a Cartesian gantry): the tip moves without turning, its position is
  /// affine in q and its orientation the same everywhere.
  [[nodiscard]] bool translates_only() const;

  /// The tip pose in the base frame. Throws std::invalid_argument when q.size() != dof().
  [[nodiscard]] Eigen::Isometry3d forward(const Eigen::VectorXd& q) const;
  /// Pose of every joint frame after its motion (size dof()), then the tip, in the base frame.
  [[nodiscard]] std::vector<Eigen::Isometry3d> frames(const Eigen::VectorXd& q) const;
  /// Geometric Jacobian of the tip in the base frame: rows 0-2 linear velocity, 3-5 angular
  /// velocity.
  [[nodiscard]] Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian(const Eigen::VectorXd& q) const;

 private:
  std::vector<ChainJoint> joints_;
  Eigen::Isometry3d tip_offset_ = Eigen::Isometry3d::Identity();
  std::string base_link_;
  std::string tip_link_;
};

/// The motion a joint adds at position q (rotation about, or translation along, `axis`).
[[nodiscard]] Eigen::Isometry3d joint_motion(JointType type, const Eigen::Vector3d& axis, double q);

/// Every link's pose in the root link's frame, indexed like RobotModel::links. `joint_positions` is
/// indexed like RobotModel::joints (entries of fixed joints are ignored); throws
/// std::invalid_argument on a size mismatch.
[[nodiscard]] std::vector<Eigen::Isometry3d> link_poses(const RobotModel& model,
                                                        const std::vector<double>& joint_positions);

}  // namespace easel::sim
