#pragma once
// The studio as Renderer meshes: the arm's visuals (posed by forward kinematics), table, canvas,
// paint pots and water cup, each with its own object id so the id buffer is ground truth.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "easel/sim/arm.hpp"
#include "easel/sim/renderer.hpp"
#include "easel/sim/scene.hpp"
#include "easel/sim/shape_mesh.hpp"

namespace easel::sim {

/// Object ids and mesh handles of a studio added to a Renderer. Ids start at `first_id` and are
/// given in this order: arm visuals (model link order), table, canvas, pots (scene order), cup.
struct StudioMeshes {
  struct Visual {
    int link = -1;  ///< index into RobotModel::links
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
    int handle = -1;
    std::uint32_t id = 0;
  };
  std::vector<Visual> arm;
  Eigen::Isometry3d arm_root = Eigen::Isometry3d::Identity();  ///< model root link in the world
  std::uint32_t table = 0, canvas = 0, water_cup = 0;
  std::vector<std::uint32_t> pots;  ///< scene.paint_pots order
  std::uint32_t last_id = 0;        ///< the highest id used
  long triangles = 0;
};

/// Adds the studio with the arm at `joints` (chain order). The arm must have its visual meshes
/// loaded (load_arm's default; a Studio's arm has none). Throws std::invalid_argument for a wrong
/// joint count or an arm visual without its mesh.
StudioMeshes add_studio(Renderer& renderer, const Scene& scene, const Arm& arm,
                        const Eigen::VectorXd& joints, std::uint32_t first_id = 1,
                        const TessellationOptions& tessellation = {});

/// The studio without the arm (table, canvas, pots, cup; `arm` stays empty): what a camera sees
/// once the arm is parked out of its view.
StudioMeshes add_studio_props(Renderer& renderer, const Scene& scene, std::uint32_t first_id = 1,
                              const TessellationOptions& tessellation = {});

/// Moves the arm's meshes to `joints` (chain order).
void pose_arm(Renderer& renderer, const StudioMeshes& meshes, const Arm& arm,
              const Eigen::VectorXd& joints);

}  // namespace easel::sim
