#pragma once
// Triangle meshes for robot links, loaded with assimp, and the rules that turn a URDF mesh
// reference into a file on disk.

#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

namespace easel::sim {

/// A triangle soup in metres, in the frame of the geometry element that referenced it.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;  ///< indices into `vertices`

  [[nodiscard]] Eigen::Vector3d min_corner() const;
  [[nodiscard]] Eigen::Vector3d max_corner() const;
};

/// How to read the up axis a mesh format declares. URDF link frames are z-up; the ROS tools (rviz,
/// Gazebo) interpret mesh coordinates as link-frame coordinates whatever the file claims, and robot
/// descriptions are authored that way.
enum class UpAxisPolicy {
  as_link_frame,    ///< use the file's coordinates as they are (ROS convention)
  convert_to_z_up,  ///< rotate a y-up file (glTF by its spec, Collada Y_UP) so that its up is +z
};

struct MeshLoadOptions {
  /// Per-axis scale from the URDF `<mesh scale>` attribute; applied after the file's own unit.
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  /// Collada files: up_axis is ignored by default (ROS convention). The file's <unit> is always
  /// honoured.
  UpAxisPolicy collada_up_axis = UpAxisPolicy::as_link_frame;
  /// glTF files are y-up by specification; converted to z-up by default so exported models stand
  /// upright.
  UpAxisPolicy gltf_up_axis = UpAxisPolicy::convert_to_z_up;
};

/// Loads every triangle of every mesh in the file (node transforms applied). Supported: STL, DAE,
/// OBJ, glTF/GLB and anything else assimp reads. Throws std::invalid_argument naming the file when
/// it is missing, unreadable or holds no triangles.
[[nodiscard]] TriangleMesh load_mesh(const std::filesystem::path& file,
                                     const MeshLoadOptions& options = {});

/// Where mesh files are looked for.
struct MeshSearchOptions {
  /// Explicit `package://<name>` roots: {name, folder}. Checked first.
  std::vector<std::pair<std::string, std::filesystem::path>> packages;
  /// Folders tried for `package://` URIs without an explicit root, and for relative paths after the
  /// URDF's own folder. The URDF's folder and its parent are always appended.
  std::vector<std::filesystem::path> search_paths;
  /// When `package://pkg/a/b/mesh.stl` is not found as <path>/pkg/a/b/mesh.stl or
  /// <path>/a/b/mesh.stl, also try the shorter tails <path>/b/mesh.stl ... so a description copied
  /// out of its ROS package (with the package's internal folders dropped) still resolves.
  bool match_path_suffixes = true;
};

/// Resolves a URDF mesh filename (`package://`, `file://`, absolute or relative to `urdf_dir`).
/// Throws std::invalid_argument listing the candidates tried when no file exists.
[[nodiscard]] std::filesystem::path resolve_mesh_path(const std::string& uri,
                                                      const std::filesystem::path& urdf_dir,
                                                      const MeshSearchOptions& options = {});

}  // namespace easel::sim
