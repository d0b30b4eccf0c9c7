#include "easel/sim/arm.hpp"

#include <stdexcept>
#include <string>
#include <vector>

namespace easel::sim {

IkTarget Arm::world_target(const Eigen::Vector3d& world_position,
                           const Eigen::Vector3d& world_axis) const {
  const Eigen::Isometry3d to_base = base_pose.inverse();
  return {to_base * world_position, to_base.linear() * world_axis.normalized()};
}

namespace {

// The default brush, as the studio's own arm carries it: a 120 mm wooden handle and 25 mm of
// bristles, along the tool's +z.
std::vector<Geometry> default_brush() {
  Geometry handle;
  handle.shape = CylinderShape{0.006, 0.120};
  handle.origin.translation() = Eigen::Vector3d(0.0, 0.0, 0.060);
  handle.rgba = Eigen::Vector4d(0.55, 0.36, 0.20, 1.0);
  Geometry bristles;
  bristles.shape = CylinderShape{0.004, 0.025};
  bristles.origin.translation() = Eigen::Vector3d(0.0, 0.0, 0.1325);
  bristles.rgba = Eigen::Vector4d(0.92, 0.86, 0.72, 1.0);
  return {handle, bristles};
}

int add_fixed_link(RobotModel& model, Link link, int parent, const Eigen::Isometry3d& origin,
                   const std::string& joint_name) {
  const int index = static_cast<int>(model.links.size());
  Joint joint;
  joint.name = joint_name;
  joint.type = JointType::fixed;
  joint.parent_link = parent;
  joint.child_link = index;
  joint.origin = origin;
  link.parent_joint = static_cast<int>(model.joints.size());
  model.links[static_cast<std::size_t>(parent)].child_joints.push_back(link.parent_joint);
  model.joints.push_back(joint);
  model.links.push_back(std::move(link));
  return index;
}

void mount_tool(RobotModel& model, const ToolMount& tool, const RobotLoadOptions& options) {
  int mount = -1;
  try {
    mount = model.link_index(tool.mount_link);
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument("scene.tool.mount_link: the arm has no link '" + tool.mount_link +
                                "'");
  }
  for (const auto& link : model.links) {
    if (link.name == kToolLink || link.name == kToolTipLink) {
      throw std::invalid_argument("scene.tool: the arm already has a link '" + link.name + "'");
    }
  }
  Link body;
  body.name = kToolLink;
  if (tool.mesh.empty()) {
    body.visuals = default_brush();
  } else {
    Geometry g;
    MeshShape shape{tool.mesh, {}};
    if (options.load_visual_meshes) {
      try {
        shape.mesh = load_mesh(tool.mesh, options.mesh);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(std::string("scene.tool.mesh: ") + e.what());
      }
    }
    g.shape = std::move(shape);
    body.visuals.push_back(std::move(g));
  }
  const int tool_link = add_fixed_link(model, std::move(body), mount, tool.mount_pose,
                                       std::string(kToolLink) + "_mount");
  Link tip;
  tip.name = kToolTipLink;
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
  tcp.translation() = Eigen::Vector3d(0.0, 0.0, tool.tcp_mm / 1000.0);
  (void)add_fixed_link(model, std::move(tip), tool_link, tcp, std::string(kToolLink) + "_tcp");
}

}  // namespace

RobotModel load_scene_robot(const Scene& scene, const RobotLoadOptions& options) {
  RobotModel model = load_robot_model(scene.arm.urdf, options);
  if (scene.tool) {
    mount_tool(model, *scene.tool, options);
  }
  return model;
}

Arm load_arm(const Scene& scene, const RobotLoadOptions& options) {
  RobotModel model = load_scene_robot(scene, options);
  KinematicChain chain(model, scene.arm.base_link, scene.arm.tool_link);
  Arm arm{std::move(model), std::move(chain), scene.arm.base_pose, Eigen::VectorXd::Zero(0)};
  const int dof = arm.chain.dof();
  if (dof == 0) {
    throw std::invalid_argument("scene.arm: the chain from base_link to tool_link has no joints");
  }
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
