#include "physics_world.hpp"

#include <BulletCollision/CollisionShapes/btShapeHull.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace easel::sim::detail {
namespace {

// Collision filter groups: only the bristle tip touches the canvas unless the arm is asked to
// collide.
constexpr int kArmGroup = 1 << 6;
constexpr int kBristleGroup = 1 << 7;
constexpr int kCanvasGroup = 1 << 8;

btVector3 bt(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}
Eigen::Vector3d eig(const btVector3& v) {
  return {v.x(), v.y(), v.z()};
}
btQuaternion bt_quat(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  return {q.x(), q.y(), q.z(), q.w()};
}
btTransform bt(const Eigen::Isometry3d& t) {
  return btTransform(bt_quat(t.linear()), bt(t.translation()));
}

// The collision shape of one piece of a link's geometry (a primitive, or a convex hull of at most
// ~200 of a mesh's vertices), or null for an empty mesh.
std::unique_ptr<btCollisionShape> collision_shape(const Geometry& geometry) {
  if (const auto* b = std::get_if<BoxShape>(&geometry.shape)) {
    return std::make_unique<btBoxShape>(bt(b->size / 2.0));
  }
  if (const auto* c = std::get_if<CylinderShape>(&geometry.shape)) {
    return std::make_unique<btCylinderShapeZ>(btVector3(c->radius, c->radius, c->length / 2.0));
  }
  if (const auto* s = std::get_if<SphereShape>(&geometry.shape)) {
    return std::make_unique<btSphereShape>(s->radius);
  }
  if (const auto* m = std::get_if<MeshShape>(&geometry.shape)) {
    if (m->mesh.vertices.empty()) return nullptr;
    auto hull = std::make_unique<btConvexHullShape>();
    const std::size_t stride = std::max<std::size_t>(1, m->mesh.vertices.size() / 200);
    for (std::size_t v = 0; v < m->mesh.vertices.size(); v += stride)
      hull->addPoint(bt(m->mesh.vertices[v]), false);
    hull->recalcLocalAabb();
    hull->setMargin(0.001);
    return hull;
  }
  return nullptr;
}

}  // namespace

// A rigid group: a link moved by a non-fixed joint (or the root) with every link fixed to it.
struct PhysicsWorld::Group {
  int root_link = -1;
  int joint = -1;         ///< model joint moving the group, -1 for the base
  int parent_group = -1;  ///< index into groups
  Eigen::Isometry3d in_parent =
      Eigen::Isometry3d::Identity();  ///< group frame in the parent group's, q = 0
  std::vector<std::pair<int, Eigen::Isometry3d>>
      members;  ///< links and their poses in the group frame
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< about com, group frame
};

PhysicsWorld::PhysicsWorld(const Arm& arm, const Scene& scene, const PhysicsOptions& physics,
                           const BrushOptions& brush)
    : physics_(physics), brush_(brush), dt_(1.0 / physics.step_hz) {
  if (!(physics.step_hz > 0.0))
    throw std::invalid_argument("PhysicsOptions.step_hz must be positive");
  if (!(brush.stiffness_n_per_mm > 0.0) || !(brush.tip_mass_kg > 0.0) ||
      !(brush.tip_radius_mm > 0.0) || !(brush.max_compression_mm > 0.0)) {
    throw std::invalid_argument(
        "BrushOptions: stiffness, tip mass, tip radius and max compression must be positive");
  }
  config_ = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher_ = std::make_unique<btCollisionDispatcher>(config_.get());
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  solver_ = std::make_unique<btMultiBodyConstraintSolver>();
  world_ = std::make_unique<btMultiBodyDynamicsWorld>(dispatcher_.get(), broadphase_.get(),
                                                      solver_.get(), config_.get());
  world_->setGravity(bt(physics.gravity));
  world_->getSolverInfo().m_numIterations = physics.solver_iterations;
  build(arm, scene);
}

PhysicsWorld::~PhysicsWorld() {
  for (auto& c : constraints_)
    world_->removeMultiBodyConstraint(c.get());
  if (canvas_) world_->removeCollisionObject(canvas_.get());
  for (auto& c : colliders_)
    world_->removeCollisionObject(c.get());
  if (body_) world_->removeMultiBody(body_.get());
}

struct PhysicsWorld::Grouping {
  std::vector<Group> groups;  ///< the base's first
  std::vector<int> group_of;  ///< per model link, -1 for links outside the simulation
  std::vector<Eigen::Isometry3d> pose_in_group;  ///< per model link
};

PhysicsWorld::Grouping PhysicsWorld::group_links(const Arm& arm) {
  const RobotModel& model = arm.model;
  const int base_link = model.link_index(arm.chain.base_link());
  Grouping grouping;
  std::vector<Group>& groups = grouping.groups;
  std::vector<int>& group_of = grouping.group_of;
  std::vector<Eigen::Isometry3d>& pose_in_group = grouping.pose_in_group;
  group_of.assign(model.links.size(), -1);
  pose_in_group.assign(model.links.size(), Eigen::Isometry3d::Identity());

  // Walk the subtree below the chain's base; the base's own ancestors stay out of the simulation.
  groups.push_back({});
  groups[0].root_link = base_link;
  std::vector<int> stack{base_link};
  group_of[static_cast<std::size_t>(base_link)] = 0;
  while (!stack.empty()) {
    const int link = stack.back();
    stack.pop_back();
    const auto li = static_cast<std::size_t>(link);
    groups[static_cast<std::size_t>(group_of[li])].members.push_back({link, pose_in_group[li]});
    for (int j : model.links[li].child_joints) {
      const Joint& joint = model.joints[static_cast<std::size_t>(j)];
      const auto ci = static_cast<std::size_t>(joint.child_link);
      if (joint.movable()) {
        Group g;
        g.root_link = joint.child_link;
        g.joint = j;
        g.parent_group = group_of[li];
        g.in_parent = pose_in_group[li] * joint.origin;
        groups.push_back(g);
        group_of[ci] = static_cast<int>(groups.size()) - 1;
        pose_in_group[ci] = Eigen::Isometry3d::Identity();
      } else {
        group_of[ci] = group_of[li];
        pose_in_group[ci] = pose_in_group[li] * joint.origin;
      }
      stack.push_back(joint.child_link);
    }
  }
  // Mass properties of each group (parallel-axis theorem). Bullet wants a diagonal inertia in the
  // link frame; products of inertia are dropped (exact for the default arm, an approximation for
  // asymmetric links).
  for (auto& g : groups) {
    for (const auto& [link, pose] : g.members) {
      const Inertial& in = model.links[static_cast<std::size_t>(link)].inertial;
      g.mass += in.mass;
      g.com += in.mass * (pose * in.origin.translation());
    }
    if (g.mass > 0.0) g.com /= g.mass;
    for (const auto& [link, pose] : g.members) {
      const Inertial& in = model.links[static_cast<std::size_t>(link)].inertial;
      const Eigen::Matrix3d r = pose.linear() * in.origin.linear();
      const Eigen::Vector3d d = pose * in.origin.translation() - g.com;
      g.inertia += r * in.inertia * r.transpose() +
                   in.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
    }
  }
  return grouping;
}

void PhysicsWorld::build(const Arm& arm, const Scene& scene) {
  const Grouping grouping = group_links(arm);
  add_multibody(arm, grouping);
  add_motors_and_limits(arm.model, grouping.groups);
  add_link_colliders(arm.model, grouping.groups);
  add_bristle_collider();
  add_canvas(scene.canvas);
  reset(arm.home);
}

void PhysicsWorld::add_multibody(const Arm& arm, const Grouping& grouping) {
  const RobotModel& model = arm.model;
  const std::vector<Group>& groups = grouping.groups;
  const int tool_link = model.link_index(arm.chain.tip_link());
  const int tool_group = grouping.group_of[static_cast<std::size_t>(tool_link)];
  const Eigen::Isometry3d tool_in_group =
      grouping.pose_in_group[static_cast<std::size_t>(tool_link)];

  const int n_links = static_cast<int>(groups.size());  // groups 1.. plus the bristle
  auto diag = [](const Group& g) {
    const double floor = 1e-6;
    return btVector3(std::max(g.inertia(0, 0), floor), std::max(g.inertia(1, 1), floor),
                     std::max(g.inertia(2, 2), floor));
  };
  body_ = std::make_unique<btMultiBody>(n_links, std::max(groups[0].mass, 1.0), diag(groups[0]),
                                        true, false);
  const Eigen::Isometry3d base_com = arm.base_pose * Eigen::Translation3d(groups[0].com);
  body_->setBaseWorldTransform(bt(base_com));

  std::vector<int> link_of_joint(model.joints.size(), -1);
  for (std::size_t gi = 1; gi < groups.size(); ++gi) {
    const Group& g = groups[gi];
    const Group& parent = groups[static_cast<std::size_t>(g.parent_group)];
    const Joint& joint = model.joints[static_cast<std::size_t>(g.joint)];
    const int link = static_cast<int>(gi) - 1;
    const int parent_link = g.parent_group - 1;  // -1 is Bullet's base
    const btQuaternion rot = bt_quat(g.in_parent.linear().transpose());
    const btVector3 parent_com_to_pivot = bt(g.in_parent.translation() - parent.com);
    const btVector3 pivot_to_com = bt(g.com);
    const double mass = std::max(g.mass, 1e-6);
    if (joint.type == JointType::prismatic) {
      body_->setupPrismatic(link, mass, diag(g), parent_link, rot, bt(joint.axis),
                            parent_com_to_pivot, pivot_to_com, true);
    } else {
      body_->setupRevolute(link, mass, diag(g), parent_link, rot, bt(joint.axis),
                           parent_com_to_pivot, pivot_to_com, true);
    }
    link_of_joint[static_cast<std::size_t>(g.joint)] = link;
  }
  bristle_link_ = n_links - 1;
  {
    const Group& g = groups[static_cast<std::size_t>(tool_group)];
    const double m = brush_.tip_mass_kg;
    const double r = brush_.tip_radius_mm / 1000.0;
    const double i = 0.4 * m * r * r;
    body_->setupPrismatic(bristle_link_, m, btVector3(i, i, i), tool_group - 1,
                          bt_quat(tool_in_group.linear().transpose()), btVector3(0, 0, 1),
                          bt(tool_in_group.translation() - g.com), btVector3(0, 0, 0), true);
  }
  body_->finalizeMultiDof();
  body_->setLinearDamping(0.0);
  body_->setAngularDamping(0.0);
  body_->setHasSelfCollision(false);
  world_->addMultiBody(body_.get());

  chain_link_.clear();
  for (const auto& cj : arm.chain.joints())
    chain_link_.push_back(link_of_joint[static_cast<std::size_t>(cj.model_joint)]);
}

void PhysicsWorld::add_motors_and_limits(const RobotModel& model,
                                         const std::vector<Group>& groups) {
  const int n_links = static_cast<int>(groups.size());  // groups 1.. plus the bristle
  // Motors and limits for every arm joint; the bristle is a spring instead.
  motors_.assign(static_cast<std::size_t>(n_links), nullptr);
  for (std::size_t gi = 1; gi < groups.size(); ++gi) {
    const Joint& joint = model.joints[static_cast<std::size_t>(groups[gi].joint)];
    const int link = static_cast<int>(gi) - 1;
    const double effort = joint.limits.effort > 0.0 ? joint.limits.effort : 1000.0;
    auto motor = std::make_unique<btMultiBodyJointMotor>(
        body_.get(), link, 0.0, effort * dt_ * physics_.motor_effort_scale);
    motors_[static_cast<std::size_t>(link)] = motor.get();
    world_->addMultiBodyConstraint(motor.get());
    constraints_.push_back(std::move(motor));
    if (std::isfinite(joint.limits.lower) && std::isfinite(joint.limits.upper) &&
        joint.type != JointType::continuous) {
      auto limit = std::make_unique<btMultiBodyJointLimitConstraint>(
          body_.get(), link, joint.limits.lower, joint.limits.upper);
      world_->addMultiBodyConstraint(limit.get());
      constraints_.push_back(std::move(limit));
    }
  }
  {
    auto limit = std::make_unique<btMultiBodyJointLimitConstraint>(
        body_.get(), bristle_link_, -brush_.max_compression_mm / 1000.0, 0.0);
    world_->addMultiBodyConstraint(limit.get());
    constraints_.push_back(std::move(limit));
  }
  bristle_damping_ = 2.0 * brush_.damping_ratio *
                     std::sqrt(brush_.stiffness_n_per_mm * 1000.0 * brush_.tip_mass_kg);
}

void PhysicsWorld::add_link_colliders(const RobotModel& model, const std::vector<Group>& groups) {
  // Colliders: compound shapes of the links' collision geometry (primitives or convex hulls of
  // meshes).
  const int arm_mask = physics_.arm_collides ? kCanvasGroup : 0;
  for (std::size_t gi = 0; gi < groups.size(); ++gi) {
    auto compound = std::make_unique<btCompoundShape>();
    for (const auto& [link, pose] : groups[gi].members) {
      for (const Geometry& geometry : model.links[static_cast<std::size_t>(link)].collisions) {
        std::unique_ptr<btCollisionShape> shape = collision_shape(geometry);
        if (!shape) continue;
        // Child frames relative to the group's centre of mass, which is Bullet's link frame origin.
        compound->addChildShape(bt(Eigen::Translation3d(-groups[gi].com) * pose * geometry.origin),
                                shape.get());
        shapes_.push_back(std::move(shape));
      }
    }
    int mask = arm_mask;
    if (compound->getNumChildShapes() == 0) {
      if (gi == 0) continue;  // the base is fixed: nothing to solve for it
      // Bullet solves a multibody constraint (a joint's motor, its limits) only in the simulation
      // island of the link's collider: a link without one hangs limp, its motor and limits
      // silently dropped (a URDF with visuals only, like the gantry's). Such a link gets a
      // millimetre sphere that collides with nothing.
      auto point = std::make_unique<btSphereShape>(1e-3);
      compound->addChildShape(btTransform::getIdentity(), point.get());
      shapes_.push_back(std::move(point));
      mask = 0;
    }
    auto collider =
        std::make_unique<btMultiBodyLinkCollider>(body_.get(), static_cast<int>(gi) - 1);
    collider->setCollisionShape(compound.get());
    world_->addCollisionObject(collider.get(), kArmGroup, mask);
    if (gi == 0) {
      body_->setBaseCollider(collider.get());
    } else {
      body_->getLink(static_cast<int>(gi) - 1).m_collider = collider.get();
    }
    shapes_.push_back(std::move(compound));
    colliders_.push_back(std::move(collider));
  }
}

void PhysicsWorld::add_bristle_collider() {
  const double r = brush_.tip_radius_mm / 1000.0;
  auto tip = std::make_unique<btCompoundShape>();
  auto sphere = std::make_unique<btSphereShape>(r);
  tip->addChildShape(btTransform(btQuaternion::getIdentity(), btVector3(0, 0, -r)), sphere.get());
  auto collider = std::make_unique<btMultiBodyLinkCollider>(body_.get(), bristle_link_);
  collider->setCollisionShape(tip.get());
  collider->setFriction(0.05);  // wet bristles glide
  world_->addCollisionObject(collider.get(), kBristleGroup, kCanvasGroup);
  body_->getLink(bristle_link_).m_collider = collider.get();
  bristle_collider_ = collider.get();
  shapes_.push_back(std::move(sphere));
  shapes_.push_back(std::move(tip));
  colliders_.push_back(std::move(collider));
}

void PhysicsWorld::add_canvas(const CanvasPlacement& c) {
  const Eigen::Vector3d half(c.width_mm / 2000.0, c.height_mm / 2000.0, c.thickness_mm / 2000.0);
  auto box = std::make_unique<btBoxShape>(bt(half));
  box->setMargin(0.0005);
  canvas_ = std::make_unique<btCollisionObject>();
  canvas_->setCollisionShape(box.get());
  canvas_->setWorldTransform(bt(
      c.pose * Eigen::Translation3d(half)));  // z into the canvas: the box lies behind the surface
  canvas_->setFriction(0.05);
  world_->addCollisionObject(canvas_.get(), kCanvasGroup, kBristleGroup | kArmGroup);
  shapes_.push_back(std::move(box));
}

void PhysicsWorld::reset(const Eigen::VectorXd& q) {
  for (int i = 0; i < body_->getNumLinks(); ++i) {
    body_->setJointPos(i, 0.0);
    body_->setJointVel(i, 0.0);
  }
  for (std::size_t i = 0; i < chain_link_.size(); ++i)
    body_->setJointPos(chain_link_[i], q[static_cast<Eigen::Index>(i)]);
  btAlignedObjectArray<btQuaternion> world_to_local;
  btAlignedObjectArray<btVector3> local_origin;
  body_->forwardKinematics(world_to_local, local_origin);
  body_->updateCollisionObjectWorldTransforms(world_to_local, local_origin);
}

void PhysicsWorld::step(const Eigen::VectorXd& q_target, const Eigen::VectorXd& qd_target) {
  for (std::size_t i = 0; i < chain_link_.size(); ++i) {
    btMultiBodyJointMotor* motor = motors_[static_cast<std::size_t>(chain_link_[i])];
    motor->setPositionTarget(q_target[static_cast<Eigen::Index>(i)], physics_.motor_position_gain);
    motor->setVelocityTarget(qd_target[static_cast<Eigen::Index>(i)], physics_.motor_velocity_gain);
  }
  // Joints off the chain (fingers, say) hold their zero position (their motors keep the default
  // targets).
  body_->clearForcesAndTorques();
  const double delta = body_->getJointPos(bristle_link_);
  const double rate = body_->getJointVel(bristle_link_);
  body_->addJointTorque(bristle_link_,
                        -brush_.stiffness_n_per_mm * 1000.0 * delta - bristle_damping_ * rate);
  // The tip's mass only exists for the integrator: cancel its weight so it does not bias the force
  // sensor.
  body_->addLinkForce(bristle_link_, -brush_.tip_mass_kg * bt(physics_.gravity));
  world_->stepSimulation(dt_, 0, dt_);
}

Eigen::VectorXd PhysicsWorld::joint_positions() const {
  Eigen::VectorXd q(static_cast<Eigen::Index>(chain_link_.size()));
  for (std::size_t i = 0; i < chain_link_.size(); ++i)
    q[static_cast<Eigen::Index>(i)] = body_->getJointPos(chain_link_[i]);
  return q;
}

double PhysicsWorld::bristle_compression_m() const {
  return std::max(0.0, -body_->getJointPos(bristle_link_));
}

ContactReading PhysicsWorld::canvas_contact() const {
  ContactReading reading;
  double impulse_sum = 0.0;
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
  const int manifolds = dispatcher_->getNumManifolds();
  for (int m = 0; m < manifolds; ++m) {
    const btPersistentManifold* manifold = dispatcher_->getManifoldByIndexInternal(m);
    const bool a_is_tip =
        manifold->getBody0() == bristle_collider_ && manifold->getBody1() == canvas_.get();
    const bool b_is_tip =
        manifold->getBody1() == bristle_collider_ && manifold->getBody0() == canvas_.get();
    if (!a_is_tip && !b_is_tip) continue;
    for (int p = 0; p < manifold->getNumContacts(); ++p) {
      const btManifoldPoint& pt = manifold->getContactPoint(p);
      const double impulse = pt.getAppliedImpulse();
      if (impulse <= 0.0) continue;
      impulse_sum += impulse;
      weighted += impulse * eig(a_is_tip ? pt.getPositionWorldOnB() : pt.getPositionWorldOnA());
    }
  }
  reading.normal_force_n = impulse_sum / dt_;
  reading.touching = reading.normal_force_n > brush_.contact_threshold_n;
  if (impulse_sum > 0.0) reading.point_world = weighted / impulse_sum;
  return reading;
}

}  // namespace easel::sim::detail
