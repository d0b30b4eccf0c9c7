#pragma once
// A robot description read from URDF: links with geometry and inertia, joints with limits, as a
// tree.
//
// Units are SI (metres, kilograms, radians). Poses are Eigen isometries from the child frame to the
// parent frame, exactly as URDF's <origin> elements say.

#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "easel/sim/mesh.hpp"

namespace easel::sim {

struct BoxShape {
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< full edge lengths
};
struct CylinderShape {
  double radius = 0.0;
  double length = 0.0;  ///< along the local z axis, centred on the origin
};
struct SphereShape {
  double radius = 0.0;
};
struct MeshShape {
  std::filesystem::path file;  ///< the resolved file
  TriangleMesh mesh;           ///< already scaled by the URDF's scale attribute
};
using Shape = std::variant<BoxShape, CylinderShape, SphereShape, MeshShape>;

struct Geometry {
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< geometry frame in the link frame
  Shape shape;
  Eigen::Vector4d rgba = Eigen::Vector4d(0.7, 0.7, 0.7, 1.0);  ///< visuals only
};

struct Inertial {
  double mass = 0.0;
  Eigen::Isometry3d origin =
      Eigen::Isometry3d::Identity();                  ///< centre of mass frame in the link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< about the centre of mass, in that frame
};

struct Link {
  std::string name;
  std::vector<Geometry> visuals;
  std::vector<Geometry> collisions;
  Inertial inertial;
  int parent_joint = -1;  ///< index into RobotModel::joints, -1 for the root
  std::vector<int> child_joints;
};

enum class JointType { revolute, continuous, prismatic, fixed };
[[nodiscard]] std::string to_string(JointType type);

struct JointLimits {
  double lower = 0.0;  ///< rad or m; -inf for continuous joints
  double upper = 0.0;
  double velocity = 0.0;  ///< rad/s or m/s (0 = unlimited, as URDF allows)
  double effort = 0.0;    ///< N·m or N
};

struct Joint {
  std::string name;
  JointType type = JointType::fixed;
  int parent_link = -1;
  int child_link = -1;
  Eigen::Isometry3d origin =
      Eigen::Isometry3d::Identity();                ///< child frame at q = 0 in the parent frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  ///< unit, in the child frame
  JointLimits limits;
  double damping = 0.0;
  double friction = 0.0;

  [[nodiscard]] bool movable() const { return type != JointType::fixed; }
};

struct RobotModel {
  std::string name;
  std::vector<Link> links;
  std::vector<Joint> joints;
  int root_link = 0;

  /// Throws std::invalid_argument naming `name` when there is no such link / joint.
  [[nodiscard]] int link_index(const std::string& name) const;
  [[nodiscard]] int joint_index(const std::string& name) const;
};

struct RobotLoadOptions {
  MeshSearchOptions search;
  MeshLoadOptions mesh;  ///< its `scale` is replaced per mesh by the URDF's scale attribute
  bool load_visual_meshes = true;
  bool load_collision_meshes = true;
  /// A moving link (one with a non-fixed parent joint) whose mass, together with the links fixed to
  /// it, is at most this is an error: a physics engine cannot accelerate it.
  double min_moving_mass_kg = 1e-6;
};

/// Parses URDF text. Mesh paths are resolved relative to `urdf_dir`. Throws std::invalid_argument
/// naming the offending element: malformed XML, an unknown joint type, a link with two parents (a
/// loop), a missing mesh, a zero-mass moving link, an axis of zero length, a lower limit above the
/// upper limit.
[[nodiscard]] RobotModel parse_robot_model(const std::string& urdf_text,
                                           const std::filesystem::path& urdf_dir,
                                           const RobotLoadOptions& options = {});

/// Reads and parses a URDF file.
[[nodiscard]] RobotModel load_robot_model(const std::filesystem::path& urdf_file,
                                          const RobotLoadOptions& options = {});

}  // namespace easel::sim
