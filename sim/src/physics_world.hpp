#pragma once
// Bullet side of the studio: the arm as a btMultiBody (fixed-joint links merged into their
// parents), a prismatic spring-loaded bristle tip on the tool, the canvas as a static box, joint
// motors and limits.

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

#include <memory>
#include <vector>

#include "easel/sim/arm.hpp"
#include "easel/sim/scene.hpp"
#include "easel/sim/studio.hpp"

namespace easel::sim::detail {

struct ContactReading {
  double normal_force_n = 0.0;
  Eigen::Vector3d point_world =
      Eigen::Vector3d::Zero();  ///< impulse-weighted contact point on the canvas
  bool touching = false;
};

class PhysicsWorld {
 public:
  PhysicsWorld(const Arm& arm, const Scene& scene, const PhysicsOptions& physics,
               const BrushOptions& brush);
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  /// Teleports the arm to q (chain order) at rest, bristle uncompressed.
  void reset(const Eigen::VectorXd& q);
  /// Sets the motor targets (chain order), applies the bristle spring and steps once.
  void step(const Eigen::VectorXd& q_target, const Eigen::VectorXd& qd_target);

  [[nodiscard]] Eigen::VectorXd joint_positions() const;
  [[nodiscard]] double bristle_compression_m() const;  ///< >= 0
  [[nodiscard]] ContactReading canvas_contact() const;
  [[nodiscard]] double dt() const { return dt_; }

 private:
  struct Group;
  struct Grouping;
  /// The links below the chain's base as rigid groups (one per movable joint), with their mass.
  [[nodiscard]] static Grouping group_links(const Arm& arm);
  void build(const Arm& arm, const Scene& scene);
  /// The multibody: a Bullet link per group but the base's, and the bristle on the tool's group.
  void add_multibody(const Arm& arm, const Grouping& grouping);
  void add_motors_and_limits(const RobotModel& model, const std::vector<Group>& groups);
  void add_link_colliders(const RobotModel& model, const std::vector<Group>& groups);
  void add_bristle_collider();
  void add_canvas(const CanvasPlacement& canvas);

  PhysicsOptions physics_;
  BrushOptions brush_;
  double dt_;
  std::unique_ptr<btDefaultCollisionConfiguration> config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btDbvtBroadphase> broadphase_;
  std::unique_ptr<btMultiBodyConstraintSolver> solver_;
  std::unique_ptr<btMultiBodyDynamicsWorld> world_;
  std::unique_ptr<btMultiBody> body_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders_;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints_;
  std::vector<btMultiBodyJointMotor*>
      motors_;  ///< per Bullet link (nullptr for the bristle), owned above
  std::unique_ptr<btCollisionObject> canvas_;
  btMultiBodyLinkCollider* bristle_collider_ = nullptr;
  std::vector<int> chain_link_;  ///< chain joint i -> Bullet link index
  int bristle_link_ = -1;
  double bristle_damping_ = 0.0;
};

}  // namespace easel::sim::detail
