#include "easel/sim/kinematics.hpp"

#include <algorithm>
#include <stdexcept>

namespace easel::sim {

Eigen::Isometry3d joint_motion(JointType type, const Eigen::Vector3d& axis, double q) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  if (type == JointType::revolute || type == JointType::continuous) {
    m.linear() = Eigen::AngleAxisd(q, axis).toRotationMatrix();
  } else if (type == JointType::prismatic) {
    m.translation() = axis * q;
  }
  return m;
}

KinematicChain::KinematicChain(const RobotModel& model, const std::string& base_link,
                               const std::string& tip_link)
    : base_link_(base_link), tip_link_(tip_link) {
  const int base = model.link_index(base_link);
  int link = model.link_index(tip_link);
  std::vector<int> path;  // joints from tip up to base
  while (link != base) {
    const int j = model.links[static_cast<std::size_t>(link)].parent_joint;
    if (j < 0) {
      throw std::invalid_argument("link '" + tip_link + "' does not descend from link '" +
                                  base_link + "'");
    }
    path.push_back(j);
    link = model.joints[static_cast<std::size_t>(j)].parent_link;
  }
  std::reverse(path.begin(), path.end());
  Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();
  for (int j : path) {
    const Joint& joint = model.joints[static_cast<std::size_t>(j)];
    pending = pending * joint.origin;
    if (!joint.movable()) continue;
    ChainJoint cj;
    cj.name = joint.name;
    cj.type = joint.type;
    cj.origin = pending;
    cj.axis = joint.axis;
    cj.limits = joint.limits;
    cj.model_joint = j;
    cj.child_link = joint.child_link;
    joints_.push_back(cj);
    pending = Eigen::Isometry3d::Identity();
  }
  tip_offset_ = pending;
}

Eigen::VectorXd KinematicChain::lower_limits() const {
  Eigen::VectorXd v(dof());
  for (int i = 0; i < dof(); ++i)
    v[i] = joints_[static_cast<std::size_t>(i)].limits.lower;
  return v;
}

Eigen::VectorXd KinematicChain::upper_limits() const {
  Eigen::VectorXd v(dof());
  for (int i = 0; i < dof(); ++i)
    v[i] = joints_[static_cast<std::size_t>(i)].limits.upper;
  return v;
}

bool KinematicChain::translates_only() const {
  return std::all_of(joints_.begin(), joints_.end(),
                     [](const ChainJoint& j) { return j.type == JointType::prismatic; });
}

std::vector<Eigen::Isometry3d> KinematicChain::frames(const Eigen::VectorXd& q) const {
  if (q.size() != dof()) {
    throw std::invalid_argument("chain " + base_link_ + " -> " + tip_link_ + ": expected " +
                                std::to_string(dof()) + " joint positions, got " +
                                std::to_string(q.size()));
  }
  std::vector<Eigen::Isometry3d> out;
  out.reserve(joints_.size() + 1);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    const ChainJoint& j = joints_[i];
    t = t * j.origin * joint_motion(j.type, j.axis, q[static_cast<Eigen::Index>(i)]);
    out.push_back(t);
  }
  out.push_back(t * tip_offset_);
  return out;
}

Eigen::Isometry3d KinematicChain::forward(const Eigen::VectorXd& q) const {
  return frames(q).back();
}

Eigen::Matrix<double, 6, Eigen::Dynamic> KinematicChain::jacobian(const Eigen::VectorXd& q) const {
  const auto f = frames(q);
  const Eigen::Vector3d tip = f.back().translation();
  Eigen::Matrix<double, 6, Eigen::Dynamic> jac(6, dof());
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    const Eigen::Vector3d axis = f[i].linear() * joints_[i].axis;
    const auto col = static_cast<Eigen::Index>(i);
    if (joints_[i].type == JointType::prismatic) {
      jac.col(col) << axis, Eigen::Vector3d::Zero();
    } else {
      jac.col(col) << axis.cross(tip - f[i].translation()), axis;
    }
  }
  return jac;
}

std::vector<Eigen::Isometry3d> link_poses(const RobotModel& model,
                                          const std::vector<double>& joint_positions) {
  if (joint_positions.size() != model.joints.size()) {
    throw std::invalid_argument("robot '" + model.name + "': expected " +
                                std::to_string(model.joints.size()) + " joint positions, got " +
                                std::to_string(joint_positions.size()));
  }
  std::vector<Eigen::Isometry3d> poses(model.links.size(), Eigen::Isometry3d::Identity());
  std::vector<int> stack{model.root_link};
  while (!stack.empty()) {
    const int link = stack.back();
    stack.pop_back();
    for (int j : model.links[static_cast<std::size_t>(link)].child_joints) {
      const Joint& joint = model.joints[static_cast<std::size_t>(j)];
      poses[static_cast<std::size_t>(joint.child_link)] =
          poses[static_cast<std::size_t>(link)] * joint.origin *
          joint_motion(joint.type, joint.axis, joint_positions[static_cast<std::size_t>(j)]);
      stack.push_back(joint.child_link);
    }
  }
  return poses;
}

}  // namespace easel::sim
