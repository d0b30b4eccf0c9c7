#include "easel/sim/arm.hpp"

#include <stdexcept>

namespace easel::sim {

IkTarget Arm::world_target(const Eigen::Vector3d& world_position,
                           const Eigen::Vector3d& world_axis) const {
  const Eigen::Isometry3d to_base = base_pose.inverse();
  return {to_base * world_position, to_base.linear() * world_axis.normalized()};
}

Arm load_arm(const Scene& scene, const RobotLoadOptions& options) {
  RobotModel model = load_robot_model(scene.arm.urdf, options);
  KinematicChain chain(model, scene.arm.base_link, scene.arm.tool_link);
  Arm arm{std::move(model), std::move(chain), scene.arm.base_pose, Eigen::VectorXd::Zero(0)};
  const int dof = arm.chain.dof();
  if (dof == 0)
    throw std::invalid_argument("scene.arm: the chain from base_link to tool_link has no joints");
  if (scene.arm.home_joints_rad.empty()) {
    arm.home = 0.5 * (arm.chain.lower_limits() + arm.chain.upper_limits());
  } else {
    if (static_cast<int>(scene.arm.home_joints_rad.size()) != dof) {
      throw std::invalid_argument("scene.arm.home_joints_rad: expected " + std::to_string(dof) +
                                  " values, got " +
                                  std::to_string(scene.arm.home_joints_rad.size()));
    }
    arm.home = Eigen::Map<const Eigen::VectorXd>(scene.arm.home_joints_rad.data(), dof);
    for (int i = 0; i < dof; ++i) {
      const auto& j = arm.chain.joints()[static_cast<std::size_t>(i)];
      if (arm.home[i] < j.limits.lower || arm.home[i] > j.limits.upper) {
        throw std::invalid_argument("scene.arm.home_joints_rad[" + std::to_string(i) +
                                    "]: outside the limits of joint '" + j.name + "'");
      }
    }
  }
  return arm;
}

IkTarget canvas_target(const Arm& arm, const CanvasPlacement& canvas,
                       const planning::ToolPoint& p) {
  return arm.world_target(canvas.to_world(p), -canvas.outward_normal());
}

}  // namespace easel::sim
