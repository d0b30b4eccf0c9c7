#pragma once
// The arm of a scene: its robot model, the base -> tool chain and where the base stands, plus the
// mapping of canvas and world targets into IK targets.

#include <Eigen/Geometry>

#include "easel/sim/ik.hpp"
#include "easel/sim/kinematics.hpp"
#include "easel/sim/robot_model.hpp"
#include "easel/sim/scene.hpp"

namespace easel::sim {

struct Arm {
  RobotModel model;
  KinematicChain chain;
  Eigen::Isometry3d base_pose = Eigen::Isometry3d::Identity();  ///< chain base in the world
  Eigen::VectorXd home;                                         ///< start configuration

  /// A world tip position with the brush axis pointing along `world_axis`, as a base-frame IK
  /// target.
  [[nodiscard]] IkTarget world_target(const Eigen::Vector3d& world_position,
                                      const Eigen::Vector3d& world_axis) const;
  /// The tip pose in the world.
  [[nodiscard]] Eigen::Isometry3d tool_pose(const Eigen::VectorXd& q) const {
    return base_pose * chain.forward(q);
  }
};

/// The scene's robot: its URDF, with the scene's tool (if any) mounted: kToolLink fixed to the
/// mount link at mount_pose, with the tool's visual (the default brush, a handle and bristles,
/// when it names no mesh; the mesh is read only with options.load_visual_meshes), and kToolTipLink
/// tcp_mm further along its +z. Throws std::invalid_argument naming the field (an unknown mount
/// link, a URDF that already has the tool's link names).
[[nodiscard]] RobotModel load_scene_robot(const Scene& scene, const RobotLoadOptions& options = {});

/// Loads the scene's robot (load_scene_robot) and cuts the chain. Throws std::invalid_argument
/// naming the problem (URDF errors, missing links, a home configuration of the wrong size or
/// outside the limits).
[[nodiscard]] Arm load_arm(const Scene& scene, const RobotLoadOptions& options = {});

/// The IK target for a trajectory point: the tip at the point, the brush axis into the canvas.
[[nodiscard]] IkTarget canvas_target(const Arm& arm, const CanvasPlacement& canvas,
                                     const planning::ToolPoint& p);

}  // namespace easel::sim
