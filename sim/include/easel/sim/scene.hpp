#pragma once
// The studio's scene file: where the arm, table, canvas, paint pots and water cup are, in the world
// frame (metres, z up). Paths inside the file are relative to the file.
//
// The canvas pose is a right-handed frame at the canvas's top-left corner with x along the
// picture's right, y down the picture and z INTO the canvas. A trajectory's tool point (x_mm, y_mm,
// z_mm) has z as height above the surface, so it maps to (x, y, -z) in that frame.

#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "easel/planning/trajectory.hpp"
#include "easel/robot/calibration.hpp"

namespace easel::sim {

struct ArmPlacement {
  std::filesystem::path urdf;  ///< absolute after loading
  std::string base_link;
  std::string
      tool_link;  ///< the brush tip frame; its +z is the brush axis pointing out of the bristles
  Eigen::Isometry3d base_pose = Eigen::Isometry3d::Identity();
  std::vector<double> home_joints_rad;  ///< one per movable joint of the base -> tool chain
};

/// A tool on the arm's flange, for an arm whose description ends at a bare flange (a UR5's tool0,
/// a Panda's hand): the scene adds it to the robot as two fixed links, kToolLink (the tool, with
/// its visual) and kToolTipLink (the bristles' tip, the chain's tool link).
struct ToolMount {
  std::string mount_link;                                        ///< the flange link
  Eigen::Isometry3d mount_pose = Eigen::Isometry3d::Identity();  ///< tool base in mount_link
  double tcp_mm = 145.0;  ///< tool base to the bristles' tip, along the tool's +z (the brush axis)
  std::filesystem::path mesh;  ///< the tool's visual, absolute after loading; empty = the brush
};

inline constexpr const char* kToolLink = "easel_tool";
inline constexpr const char* kToolTipLink = "easel_tool_tip";

struct TablePlacement {
  std::filesystem::path mesh;  ///< optional (empty: none); for renderers
  double top_height_m = 0.0;
  Eigen::Vector2d size_m = Eigen::Vector2d(1.4, 1.4);
};

struct CanvasPlacement {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  double width_mm = 0.0;
  double height_mm = 0.0;
  double thickness_mm = 5.0;

  /// The canvas frame in the world (mm): the robot module's one canvas frame and flip.
  [[nodiscard]] robot::CanvasCalibration frame_mm() const;
  /// A canvas-frame tool point (planning convention, mm) in the world (m).
  [[nodiscard]] Eigen::Vector3d to_world(const planning::ToolPoint& p) const;
  /// A world point (m) in planning's canvas convention (mm, z = height above the surface).
  [[nodiscard]] planning::ToolPoint to_canvas(const Eigen::Vector3d& world) const;
  /// Unit normal pointing out of the canvas (towards the brush), in the world.
  [[nodiscard]] Eigen::Vector3d outward_normal() const { return -pose.linear().col(2); }
};

struct PaintPot {
  int colour = 0;
  Eigen::Vector3d rgb = Eigen::Vector3d::Zero();         ///< linear 0..1 paint colour
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< centre of the pot's base
};

struct Container {
  std::filesystem::path mesh;
  Eigen::Vector3d position_m =
      Eigen::Vector3d::Zero();  ///< centre of the base (unused for the pot template)
  double radius_mm = 30.0;
  double depth_mm = 40.0;
};

struct Scene {
  ArmPlacement arm;
  /// Mounted on the arm (then arm.tool_link is kToolTipLink); none: the URDF has its own brush.
  std::optional<ToolMount> tool;
  TablePlacement table;
  CanvasPlacement canvas;
  std::vector<PaintPot> paint_pots;
  Container pot;  ///< the shape shared by every paint pot
  Container water_cup;

  /// Throws std::invalid_argument naming the colour when no pot holds it.
  [[nodiscard]] const PaintPot& pot_for(int colour) const;
};

/// Strict: unknown fields, missing required fields, wrong types, non-positive sizes and duplicate
/// pot colours throw std::invalid_argument naming the field (e.g. "scene.canvas.width_mm").
[[nodiscard]] Scene parse_scene(const std::string& json_text,
                                const std::filesystem::path& base_dir);
[[nodiscard]] Scene load_scene(const std::filesystem::path& scene_file);

}  // namespace easel::sim
