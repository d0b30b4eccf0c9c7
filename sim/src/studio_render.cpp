#include "easel/sim/studio_render.hpp"

#include <algorithm>
#include <stdexcept>
#include <variant>

namespace easel::sim {
namespace {

Eigen::Isometry3d at(const Eigen::Vector3d& t) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = t;
  return p;
}

std::vector<Eigen::Isometry3d> arm_link_poses(const Arm& arm, const Eigen::VectorXd& q,
                                              Eigen::Isometry3d& root) {
  if (q.size() != arm.chain.dof()) {
    throw std::invalid_argument("add_studio: joints: expected " + std::to_string(arm.chain.dof()) +
                                " values (chain order), got " + std::to_string(q.size()));
  }
  std::vector<double> all(arm.model.joints.size(), 0.0);
  for (std::size_t j = 0; j < all.size(); ++j) {
    const auto& l = arm.model.joints[j].limits;
    if (arm.model.joints[j].movable()) all[j] = std::clamp(0.0, l.lower, l.upper);
  }
  for (int i = 0; i < arm.chain.dof(); ++i)
    all[static_cast<std::size_t>(arm.chain.joints()[static_cast<std::size_t>(i)].model_joint)] =
        q[i];
  auto poses = link_poses(arm.model, all);
  const int base = arm.model.link_index(arm.chain.base_link());
  root = arm.base_pose * poses[static_cast<std::size_t>(base)].inverse();
  return poses;
}

}  // namespace

StudioMeshes add_studio_props(Renderer& r, const Scene& scene, std::uint32_t first_id,
                              const TessellationOptions& tessellation) {
  if (first_id == 0) throw std::invalid_argument("add_studio_props: first_id 0 is the background");
  StudioMeshes out;
  std::uint32_t id = first_id;
  auto add = [&](const TriangleMesh& m, const Eigen::Vector3d& rgb, const Eigen::Isometry3d& p) {
    out.triangles += static_cast<long>(m.triangles.size());
    out.last_id = id;
    const int handle = r.add_mesh(m, rgb, id, p);
    return std::pair{handle, id++};
  };
  TriangleMesh table;
  if (!scene.table.mesh.empty()) {
    table = load_mesh(scene.table.mesh);
  } else {
    table =
        shape_mesh(BoxShape{Eigen::Vector3d(scene.table.size_m.x(), scene.table.size_m.y(), 0.03)});
    for (auto& v : table.vertices)
      v.z() += scene.table.top_height_m - 0.015;
  }
  out.table = add(table, {0.55, 0.42, 0.30}, Eigen::Isometry3d::Identity()).second;
  const Eigen::Vector3d board(scene.canvas.width_mm / 1000.0, scene.canvas.height_mm / 1000.0,
                              scene.canvas.thickness_mm / 1000.0);
  out.canvas =
      add(shape_mesh(BoxShape{board}), {0.96, 0.95, 0.92}, scene.canvas.pose * at(0.5 * board))
          .second;
  const TriangleMesh pot = container_mesh(scene.pot, tessellation);
  for (const auto& p : scene.paint_pots)
    out.pots.push_back(add(pot, p.rgb, at(p.position_m)).second);
  out.water_cup = add(container_mesh(scene.water_cup, tessellation), {0.80, 0.86, 0.92},
                      at(scene.water_cup.position_m))
                      .second;
  return out;
}

StudioMeshes add_studio(Renderer& r, const Scene& scene, const Arm& arm,
                        const Eigen::VectorXd& joints, std::uint32_t first_id,
                        const TessellationOptions& tessellation) {
  if (first_id == 0) throw std::invalid_argument("add_studio: first_id 0 is the background");
  StudioMeshes out;
  const auto poses = arm_link_poses(arm, joints, out.arm_root);
  std::uint32_t id = first_id;
  auto add = [&](const TriangleMesh& m, const Eigen::Vector3d& rgb, const Eigen::Isometry3d& p) {
    out.triangles += static_cast<long>(m.triangles.size());
    out.last_id = id;
    const int handle = r.add_mesh(m, rgb, id, p);
    return std::pair{handle, id++};
  };
  for (std::size_t l = 0; l < arm.model.links.size(); ++l) {
    const Link& link = arm.model.links[l];
    for (const auto& g : link.visuals) {
      if (const auto* m = std::get_if<MeshShape>(&g.shape);
          m != nullptr && m->mesh.vertices.empty()) {
        throw std::invalid_argument("add_studio: link '" + link.name +
                                    "' visual mesh was not loaded (load the arm with its visuals)");
      }
      const auto [handle, vid] = add(shape_mesh(g.shape, tessellation), g.rgba.head<3>(),
                                     out.arm_root * poses[l] * g.origin);
      out.arm.push_back({static_cast<int>(l), g.origin, handle, vid});
    }
  }
  const StudioMeshes props = add_studio_props(r, scene, id, tessellation);
  out.table = props.table;
  out.canvas = props.canvas;
  out.pots = props.pots;
  out.water_cup = props.water_cup;
  out.last_id = props.last_id;
  out.triangles += props.triangles;
  return out;
}

void pose_arm(Renderer& r, const StudioMeshes& meshes, const Arm& arm,
              const Eigen::VectorXd& joints) {
  Eigen::Isometry3d root;
  const auto poses = arm_link_poses(arm, joints, root);
  for (const auto& v : meshes.arm)
    r.set_pose(v.handle, root * poses[static_cast<std::size_t>(v.link)] * v.origin);
}

}  // namespace easel::sim
