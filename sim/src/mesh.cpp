#include "easel/sim/mesh.hpp"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <limits>
#include <stdexcept>
#include <system_error>

namespace easel::sim {
namespace fs = std::filesystem;

namespace {

std::string lower_extension(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

Eigen::Matrix4d to_eigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  out << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3,
      m.d4;
  return out;
}

void collect(const aiScene& scene, const aiNode& node, const Eigen::Matrix4d& parent,
             TriangleMesh& out) {
  const Eigen::Matrix4d transform = parent * to_eigen(node.mTransformation);
  for (unsigned i = 0; i < node.mNumMeshes; ++i) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[i]];
    const int base = static_cast<int>(out.vertices.size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D& p = mesh.mVertices[v];
      const Eigen::Vector4d world = transform * Eigen::Vector4d(p.x, p.y, p.z, 1.0);
      out.vertices.emplace_back(world.head<3>());
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines carry no surface
      out.triangles.emplace_back(base + static_cast<int>(face.mIndices[0]),
                                 base + static_cast<int>(face.mIndices[1]),
                                 base + static_cast<int>(face.mIndices[2]));
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c)
    collect(scene, *node.mChildren[c], transform, out);
}

// Rotation taking a y-up frame to z-up: +90 degrees about x (y -> z, z -> -y).
Eigen::Matrix4d y_up_to_z_up() {
  Eigen::Matrix4d r = Eigen::Matrix4d::Identity();
  r.block<3, 3>(0, 0) =
      Eigen::AngleAxisd(EIGEN_PI / 2.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return r;
}

}  // namespace

Eigen::Vector3d TriangleMesh::min_corner() const {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  for (const auto& v : vertices)
    lo = lo.cwiseMin(v);
  return lo;
}

Eigen::Vector3d TriangleMesh::max_corner() const {
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  for (const auto& v : vertices)
    hi = hi.cwiseMax(v);
  return hi;
}

TriangleMesh load_mesh(const fs::path& file, const MeshLoadOptions& options) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) {
    throw std::invalid_argument("mesh '" + file.string() + "': file not found");
  }
  const std::string ext = lower_extension(file);
  const bool collada = ext == ".dae";
  const bool gltf = ext == ".gltf" || ext == ".glb";

  Assimp::Importer importer;
  // Assimp turns Collada files into its own y-up convention. For the ROS convention it must keep
  // the file's coordinates; for z-up conversion it may normalise to y-up, and the rotation below
  // takes y-up to z-up.
  const bool collada_as_is = options.collada_up_axis == UpAxisPolicy::as_link_frame;
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, collada_as_is);
  const aiScene* scene =
      importer.ReadFile(file.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                           aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw std::invalid_argument("mesh '" + file.string() + "': " + importer.GetErrorString());
  }

  Eigen::Matrix4d root = Eigen::Matrix4d::Identity();
  if ((collada && !collada_as_is) ||
      (gltf && options.gltf_up_axis == UpAxisPolicy::convert_to_z_up)) {
    root = y_up_to_z_up();
  }

  TriangleMesh mesh;
  collect(*scene, *scene->mRootNode, root, mesh);
  if (mesh.triangles.empty()) {
    throw std::invalid_argument("mesh '" + file.string() + "': no triangles");
  }
  for (auto& v : mesh.vertices)
    v = v.cwiseProduct(options.scale);
  return mesh;
}

fs::path resolve_mesh_path(const std::string& uri, const fs::path& urdf_dir,
                           const MeshSearchOptions& options) {
  std::vector<fs::path> candidates;
  std::vector<fs::path> roots = options.search_paths;
  roots.push_back(urdf_dir);
  roots.push_back(urdf_dir.parent_path());

  const std::string package_prefix = "package://";
  const std::string file_prefix = "file://";
  if (uri.rfind(package_prefix, 0) == 0) {
    const std::string rest = uri.substr(package_prefix.size());
    const auto slash = rest.find('/');
    if (slash == std::string::npos || slash == 0) {
      throw std::invalid_argument("mesh '" + uri +
                                  "': package URI without a package name and path");
    }
    const std::string package = rest.substr(0, slash);
    const fs::path relative = rest.substr(slash + 1);
    for (const auto& [name, dir] : options.packages) {
      if (name == package) candidates.push_back(dir / relative);
    }
    for (const auto& root : roots) {
      candidates.push_back(root / package / relative);
      candidates.push_back(root / relative);
    }
    if (options.match_path_suffixes) {
      std::vector<fs::path> parts(relative.begin(), relative.end());
      for (std::size_t skip = 1; skip < parts.size(); ++skip) {
        fs::path tail;
        for (std::size_t i = skip; i < parts.size(); ++i)
          tail /= parts[i];
        for (const auto& root : roots)
          candidates.push_back(root / tail);
      }
    }
  } else if (uri.rfind(file_prefix, 0) == 0) {
    candidates.emplace_back(uri.substr(file_prefix.size()));
  } else {
    const fs::path path = uri;
    if (path.is_absolute()) {
      candidates.push_back(path);
    } else {
      for (const auto& root : roots)
        candidates.push_back(root / path);
    }
  }

  std::error_code ec;
  for (const auto& c : candidates) {
    if (fs::is_regular_file(c, ec)) return c.lexically_normal();
  }
  std::string tried;
  for (std::size_t i = 0; i < candidates.size() && i < 6; ++i) {
    tried.append(" ").append(candidates[i].string());
  }
  if (candidates.size() > 6) tried += " ...";
  throw std::invalid_argument("mesh '" + uri + "': file not found (tried" + tried + ")");
}

}  // namespace easel::sim
