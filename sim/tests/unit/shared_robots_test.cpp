// The UR5 and Panda descriptions from the evaluation data: every link and mesh loads, and the joint
// chain and limits agree with values read straight out of the URDF text.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "easel/sim/kinematics.hpp"
#include "easel/sim/robot_model.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::sim {
namespace {

namespace fs = std::filesystem;

struct TextJoint {
  std::string type, parent, child;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  double lower = 0.0, upper = 0.0;
  bool has_limit = false;
};

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Plain string scanning (std::regex trips GCC 12's -Wmaybe-uninitialized under the sanitizer
// build).
std::string attribute(const std::string& element, const std::string& name) {
  for (std::size_t at = element.find(name + "=\""); at != std::string::npos;
       at = element.find(name + "=\"", at + 1)) {
    if (at == 0 || !std::isspace(static_cast<unsigned char>(element[at - 1]))) continue;
    const std::size_t begin = at + name.size() + 2;
    return element.substr(begin, element.find('"', begin) - begin);
  }
  return "";
}

// The opening tag `<tag ...>` inside `text`, or "" when absent.
std::string tag(const std::string& text, const std::string& name) {
  const std::size_t at = text.find("<" + name);
  if (at == std::string::npos) return "";
  return text.substr(at, text.find('>', at) - at);
}

Eigen::Vector3d triple(const std::string& text) {
  std::istringstream in(text);
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  in >> v[0] >> v[1] >> v[2];
  return v;
}

// Joints with a body (skips the <joint name=...> references inside <transmission> blocks, which
// have no type).
std::map<std::string, TextJoint> joints_from_text(const std::string& urdf) {
  std::map<std::string, TextJoint> joints;
  for (std::size_t at = urdf.find("<joint"); at != std::string::npos;
       at = urdf.find("<joint", at + 1)) {
    const std::size_t head_end = urdf.find('>', at);
    const std::string head = urdf.substr(at, head_end - at);
    if (attribute(head, "type").empty()) continue;
    const std::string body = urdf.substr(head_end, urdf.find("</joint>", head_end) - head_end);
    TextJoint j;
    j.type = attribute(head, "type");
    j.parent = attribute(tag(body, "parent"), "link");
    j.child = attribute(tag(body, "child"), "link");
    if (const std::string origin = tag(body, "origin"); !origin.empty()) {
      const Eigen::Vector3d xyz = triple(attribute(origin, "xyz"));
      const Eigen::Vector3d rpy = triple(attribute(origin, "rpy"));
      j.origin.translation() = xyz;
      j.origin.linear() = (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
                           Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                           Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                              .toRotationMatrix();
    }
    if (const std::string axis = tag(body, "axis"); !axis.empty()) {
      j.axis = triple(attribute(axis, "xyz")).normalized();
    }
    if (const std::string limit = tag(body, "limit"); !limit.empty()) {
      j.has_limit = true;
      j.lower = attribute(limit, "lower").empty() ? 0.0 : std::stod(attribute(limit, "lower"));
      j.upper = attribute(limit, "upper").empty() ? 0.0 : std::stod(attribute(limit, "upper"));
    }
    joints[attribute(head, "name")] = j;
  }
  return joints;
}

std::size_t count_occurrences(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1))
    ++n;
  return n;
}

void check_robot(const fs::path& urdf_file, const std::string& base, const std::string& tip,
                 const std::vector<std::string>& expected_chain) {
  const std::string text = read_text(urdf_file);
  const RobotModel model = load_robot_model(urdf_file);

  EXPECT_EQ(model.links.size(), count_occurrences(text, "<link name"));
  std::size_t mesh_count = 0;
  for (const Link& link : model.links) {
    for (const auto* list : {&link.visuals, &link.collisions}) {
      for (const Geometry& g : *list) {
        if (const auto* m = std::get_if<MeshShape>(&g.shape)) {
          ++mesh_count;
          EXPECT_FALSE(m->mesh.triangles.empty()) << link.name << " " << m->file;
        }
      }
    }
  }
  EXPECT_EQ(mesh_count, count_occurrences(text, "<mesh "));

  const auto text_joints = joints_from_text(text);
  ASSERT_EQ(model.joints.size(), text_joints.size());
  for (const Joint& joint : model.joints) {
    const TextJoint& t = text_joints.at(joint.name);
    EXPECT_EQ(to_string(joint.type), t.type) << joint.name;
    EXPECT_EQ(model.links[static_cast<std::size_t>(joint.parent_link)].name, t.parent)
        << joint.name;
    EXPECT_EQ(model.links[static_cast<std::size_t>(joint.child_link)].name, t.child) << joint.name;
    if (t.has_limit && joint.type != JointType::continuous) {
      EXPECT_DOUBLE_EQ(joint.limits.lower, t.lower) << joint.name;
      EXPECT_DOUBLE_EQ(joint.limits.upper, t.upper) << joint.name;
    }
  }

  const KinematicChain chain(model, base, tip);
  std::vector<std::string> names;
  for (const auto& j : chain.joints())
    names.push_back(j.name);
  EXPECT_EQ(names, expected_chain);

  // Forward kinematics against the chain composed from the text, walking child -> parent.
  std::mt19937 rng(3);
  for (int trial = 0; trial < 4; ++trial) {
    Eigen::VectorXd q(chain.dof());
    for (int i = 0; i < chain.dof(); ++i) {
      const auto& lim = chain.joints()[static_cast<std::size_t>(i)].limits;
      q[i] = std::uniform_real_distribution<double>(std::max(lim.lower, -3.0),
                                                    std::min(lim.upper, 3.0))(rng);
    }
    std::map<std::string, double> q_of;
    for (int i = 0; i < chain.dof(); ++i)
      q_of[names[static_cast<std::size_t>(i)]] = q[i];
    Eigen::Isometry3d expected = Eigen::Isometry3d::Identity();
    std::string link = tip;
    while (link != base) {
      auto it = std::find_if(text_joints.begin(), text_joints.end(),
                             [&](const auto& kv) { return kv.second.child == link; });
      ASSERT_NE(it, text_joints.end()) << link;
      Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
      if (q_of.count(it->first)) {
        if (it->second.type == "prismatic") {
          motion.translation() = it->second.axis * q_of[it->first];
        } else {
          motion.linear() = Eigen::AngleAxisd(q_of[it->first], it->second.axis).toRotationMatrix();
        }
      }
      expected = it->second.origin * motion * expected;
      link = it->second.parent;
    }
    EXPECT_TRUE(chain.forward(q).isApprox(expected, 1e-9)) << "trial " << trial;
  }
}

TEST(SharedRobots, Ur5LoadsAndMatchesItsText) {
  EASEL_REQUIRE_SHARED(dir, "data/ur5");
  check_robot(dir / "urdf" / "ur5_robot.urdf", "base_link", "tool0",
              {"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
               "wrist_2_joint", "wrist_3_joint"});
}

TEST(SharedRobots, Ur5VisualMeshesAgreeWithCollisionMeshes) {
  // The Collada visuals and the STL collisions describe the same body: their extents agree when the
  // Collada unit and up-axis rules are right.
  EASEL_REQUIRE_SHARED(dir, "data/ur5");
  const RobotModel model = load_robot_model(dir / "urdf" / "ur5_robot.urdf");
  for (const Link& link : model.links) {
    if (link.visuals.empty() || link.collisions.empty()) continue;
    const auto* v = std::get_if<MeshShape>(&link.visuals[0].shape);
    const auto* c = std::get_if<MeshShape>(&link.collisions[0].shape);
    if (v == nullptr || c == nullptr) continue;
    EXPECT_TRUE(v->mesh.max_corner().isApprox(c->mesh.max_corner(), 0.2) ||
                (v->mesh.max_corner() - c->mesh.max_corner()).norm() < 0.02)
        << link.name << ": " << v->mesh.max_corner().transpose() << " vs "
        << c->mesh.max_corner().transpose();
    EXPECT_LT((v->mesh.min_corner() - c->mesh.min_corner()).norm(), 0.02) << link.name;
  }
}

TEST(SharedRobots, PandaLoadsAndMatchesItsText) {
  EASEL_REQUIRE_SHARED(dir, "data/franka_panda");
  check_robot(dir / "urdf" / "panda.urdf", "panda_link0", "panda_hand_tcp",
              {"panda_joint1", "panda_joint2", "panda_joint3", "panda_joint4", "panda_joint5",
               "panda_joint6", "panda_joint7"});
}

}  // namespace
}  // namespace easel::sim
