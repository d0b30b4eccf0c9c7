#include "easel/sim/robot_model.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <vector>

namespace easel::sim {
namespace fs = std::filesystem;

namespace {

// urdfdom reports why it rejected a file only through console_bridge. The handler is
// process-global, so a mutex serialises parses while it is swapped in.
class CapturingOutput final : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR)
      errors += (errors.empty() ? "" : "; ") + text;
  }
  std::string errors;
};

// urdfdom links the parsed links and joints with shared_ptrs before it checks that they form a
// tree with one root; when that check fails it returns null and the cycles it made leak (found by
// fuzz/urdf_fuzz.cpp: a joint making the root a child again). So the joint graph is checked here
// first: every joint names a parent and a child link, different and existing, no link has two
// parent joints, exactly one link has none.
// Malformed elements are left to urdfdom, which refuses them before linking anything.
void check_joint_graph(const std::string& urdf_text) {
  TiXmlDocument doc;
  doc.Parse(urdf_text.c_str());
  const TiXmlElement* robot = doc.Error() ? nullptr : doc.FirstChildElement("robot");
  if (robot == nullptr) return;
  std::set<std::string> links;
  for (const auto* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    if (const char* name = l->Attribute("name")) links.insert(name);
  }
  std::map<std::string, std::string> parent_joint;  // child link -> joint
  for (const auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const auto* p = j->FirstChildElement("parent");
    const auto* c = j->FirstChildElement("child");
    const char* name = j->Attribute("name");
    const char* parent = p ? p->Attribute("link") : nullptr;
    const char* child = c ? c->Attribute("link") : nullptr;
    if (!name) return;  // urdfdom refuses an unnamed joint before linking anything
    const std::string where = std::string("joint '") + name + "'";
    // urdfdom takes a joint without a parent or child link when it parses it and refuses it only
    // while linking the tree, after the joints before it (by name) were linked: with a joint
    // whose parent is its own child among those, the cycle leaked (fuzz/urdf_fuzz.cpp).
    if (!parent) throw std::invalid_argument(where + ": no parent link given");
    if (!child) throw std::invalid_argument(where + ": no child link given");
    if (std::string_view(parent) == child) {
      throw std::invalid_argument(where + ": its parent and child are the same link '" +
                                  std::string(child) + "'");
    }
    if (!links.contains(parent))
      throw std::invalid_argument(where + ": no parent link '" + parent + "'");
    if (!links.contains(child))
      throw std::invalid_argument(where + ": no child link '" + child + "'");
    if (const auto [it, added] = parent_joint.emplace(child, name); !added) {
      throw std::invalid_argument("link '" + std::string(child) + "' has two parent joints ('" +
                                  it->second + "' and '" + name + "'): URDF describes a tree");
    }
  }
  std::vector<std::string> roots;
  for (const auto& l : links) {
    if (!parent_joint.contains(l)) roots.push_back(l);
  }
  if (roots.size() != 1) {
    std::string list;
    for (const auto& r : roots)
      list += (list.empty() ? "" : ", ") + r;
    throw std::invalid_argument(
        "URDF needs exactly one root link (a link no joint has as child); " +
        (roots.empty() ? std::string("every link has a parent (a loop)") : "found " + list));
  }
}

// TinyXML 2.6 (urdfdom's XML parser, and ours in check_joint_graph) steps over a UTF-8 lead byte's
// whole sequence without looking at the bytes it skips: a sequence cut short by the end of the text
// jumps over the terminating NUL and reads on past the buffer (found by fuzz/urdf_fuzz.cpp as an
// ASan heap-buffer-overflow inside TiXmlBase::ReadName). So the text must be well-formed UTF-8 (RFC
// 3629) without NUL bytes before either parser sees it; XML text has to be that anyway.
void check_utf8(const std::string& text) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  const auto refuse = [](std::size_t at, const char* what) {
    throw std::invalid_argument("URDF is not UTF-8 text: " + std::string(what) + " at byte " +
                                std::to_string(at));
  };
  for (std::size_t i = 0; i < n;) {
    const unsigned char c = bytes[i];
    if (c == 0) refuse(i, "a NUL byte");
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t length = 0;
    unsigned char low = 0x80, high = 0xBF;  // the allowed range of the second byte
    if (c >= 0xC2 && c <= 0xDF) {
      length = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      length = 3;
      if (c == 0xE0) low = 0xA0;   // no overlong forms
      if (c == 0xED) high = 0x9F;  // no surrogates
    } else if (c >= 0xF0 && c <= 0xF4) {
      length = 4;
      if (c == 0xF0) low = 0x90;
      if (c == 0xF4) high = 0x8F;  // nothing above U+10FFFF
    } else {
      refuse(i, "an invalid lead byte");
    }
    if (n - i < length) refuse(i, "a sequence cut short by the end of the text");
    for (std::size_t k = 1; k < length; ++k) {
      const unsigned char b = bytes[i + k];
      const bool ok = k == 1 ? (b >= low && b <= high) : (b >= 0x80 && b <= 0xBF);
      if (!ok) refuse(i, "an incomplete sequence");
    }
    i += length;
  }
}

std::mutex& parser_mutex() {
  static std::mutex m;
  return m;
}

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  if (q.norm() < 1e-12) q = Eigen::Quaterniond::Identity();
  out.linear() = q.normalized().toRotationMatrix();
  return out;
}

Shape convert_shape(const urdf::GeometrySharedPtr& geometry, const std::string& where,
                    bool load_meshes, const fs::path& urdf_dir, const RobotLoadOptions& options) {
  if (!geometry) throw std::invalid_argument(where + ": no geometry");
  switch (geometry->type) {
    case urdf::Geometry::BOX: {
      const auto& box = static_cast<const urdf::Box&>(*geometry);
      return BoxShape{Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z)};
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(*geometry);
      return CylinderShape{c.radius, c.length};
    }
    case urdf::Geometry::SPHERE:
      return SphereShape{static_cast<const urdf::Sphere&>(*geometry).radius};
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(*geometry);
      MeshShape shape;
      try {
        shape.file = resolve_mesh_path(m.filename, urdf_dir, options.search);
        if (load_meshes) {
          MeshLoadOptions mesh_options = options.mesh;
          mesh_options.scale = Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z);
          if (!mesh_options.scale.allFinite())
            throw std::invalid_argument("mesh scale is not finite");
          shape.mesh = load_mesh(shape.file, mesh_options);
        }
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(where + ": " + e.what());
      }
      return shape;
    }
  }
  throw std::invalid_argument(where + ": unknown geometry type");
}

void check_finite_positive(double value, const std::string& what) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(what + " must be a positive number");
  }
}

void check_shape(const Shape& shape, const std::string& where) {
  if (const auto* b = std::get_if<BoxShape>(&shape)) {
    for (int i = 0; i < 3; ++i)
      check_finite_positive(b->size[i], where + ": box size");
  } else if (const auto* c = std::get_if<CylinderShape>(&shape)) {
    check_finite_positive(c->radius, where + ": cylinder radius");
    check_finite_positive(c->length, where + ": cylinder length");
  } else if (const auto* s = std::get_if<SphereShape>(&shape)) {
    check_finite_positive(s->radius, where + ": sphere radius");
  }
}

Link convert_link(const urdf::Link& in, const fs::path& urdf_dir, const RobotLoadOptions& options) {
  Link link;
  link.name = in.name;
  const std::string where = "link '" + in.name + "'";
  for (std::size_t i = 0; i < in.visual_array.size(); ++i) {
    const auto& v = *in.visual_array[i];
    Geometry g;
    g.origin = to_isometry(v.origin);
    if (!g.origin.matrix().allFinite())
      throw std::invalid_argument(where + " visual: origin is not finite");
    g.shape = convert_shape(v.geometry, where + " visual " + std::to_string(i),
                            options.load_visual_meshes, urdf_dir, options);
    check_shape(g.shape, where + " visual " + std::to_string(i));
    if (v.material)
      g.rgba = Eigen::Vector4d(v.material->color.r, v.material->color.g, v.material->color.b,
                               v.material->color.a);
    link.visuals.push_back(std::move(g));
  }
  for (std::size_t i = 0; i < in.collision_array.size(); ++i) {
    const auto& c = *in.collision_array[i];
    Geometry g;
    g.origin = to_isometry(c.origin);
    if (!g.origin.matrix().allFinite())
      throw std::invalid_argument(where + " collision: origin is not finite");
    g.shape = convert_shape(c.geometry, where + " collision " + std::to_string(i),
                            options.load_collision_meshes, urdf_dir, options);
    check_shape(g.shape, where + " collision " + std::to_string(i));
    link.collisions.push_back(std::move(g));
  }
  if (in.inertial) {
    const auto& i = *in.inertial;
    if (!std::isfinite(i.mass) || i.mass < 0.0) {
      throw std::invalid_argument(where + ": inertial mass must be a non-negative number");
    }
    link.inertial.mass = i.mass;
    link.inertial.origin = to_isometry(i.origin);
    if (!link.inertial.origin.matrix().allFinite()) {
      throw std::invalid_argument(where + ": inertial origin is not finite");
    }
    link.inertial.inertia << i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz;
    if (!link.inertial.inertia.allFinite()) {
      throw std::invalid_argument(where + ": inertia has a non-finite entry");
    }
  }
  return link;
}

JointType convert_joint_type(const urdf::Joint& j) {
  switch (j.type) {
    case urdf::Joint::REVOLUTE:
      return JointType::revolute;
    case urdf::Joint::CONTINUOUS:
      return JointType::continuous;
    case urdf::Joint::PRISMATIC:
      return JointType::prismatic;
    case urdf::Joint::FIXED:
      return JointType::fixed;
    case urdf::Joint::FLOATING:
      throw std::invalid_argument("joint '" + j.name +
                                  "': type 'floating' is not supported (revolute, continuous, "
                                  "prismatic, fixed)");
    case urdf::Joint::PLANAR:
      throw std::invalid_argument("joint '" + j.name +
                                  "': type 'planar' is not supported (revolute, continuous, "
                                  "prismatic, fixed)");
    case urdf::Joint::UNKNOWN:
      break;
  }
  throw std::invalid_argument("joint '" + j.name + "': unknown joint type");
}

Joint convert_joint(const urdf::Joint& in, const RobotModel& model) {
  Joint joint;
  joint.name = in.name;
  const std::string where = "joint '" + in.name + "'";
  joint.type = convert_joint_type(in);
  try {
    joint.parent_link = model.link_index(in.parent_link_name);
    joint.child_link = model.link_index(in.child_link_name);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(where + ": " + e.what());
  }
  joint.origin = to_isometry(in.parent_to_joint_origin_transform);
  if (!joint.origin.matrix().allFinite())
    throw std::invalid_argument(where + ": origin is not finite");
  if (joint.movable()) {
    const Eigen::Vector3d axis(in.axis.x, in.axis.y, in.axis.z);
    if (!axis.allFinite() || axis.norm() < 1e-9)
      throw std::invalid_argument(where + ": axis has zero length");
    joint.axis = axis.normalized();
  }
  if (joint.type == JointType::continuous) {
    joint.limits.lower = -std::numeric_limits<double>::infinity();
    joint.limits.upper = std::numeric_limits<double>::infinity();
  }
  if (in.limits) {
    if (joint.type != JointType::continuous) {
      joint.limits.lower = in.limits->lower;
      joint.limits.upper = in.limits->upper;
    }
    joint.limits.velocity = in.limits->velocity;
    joint.limits.effort = in.limits->effort;
  }
  if (std::isnan(joint.limits.lower) || std::isnan(joint.limits.upper)) {
    throw std::invalid_argument(where + ": limits are not numbers");
  }
  if (joint.limits.lower > joint.limits.upper) {
    throw std::invalid_argument(where + ": lower limit " + std::to_string(joint.limits.lower) +
                                " is above upper limit " + std::to_string(joint.limits.upper));
  }
  if (joint.type == JointType::revolute || joint.type == JointType::prismatic) {
    if (joint.limits.lower == 0.0 && joint.limits.upper == 0.0 && !in.limits) {
      throw std::invalid_argument(where + ": a " + to_string(joint.type) + " joint needs <limit>");
    }
  }
  if (in.dynamics) {
    joint.damping = in.dynamics->damping;
    joint.friction = in.dynamics->friction;
  }
  return joint;
}

double rigid_group_mass(const RobotModel& model, int link) {
  double mass = model.links[static_cast<std::size_t>(link)].inertial.mass;
  for (int j : model.links[static_cast<std::size_t>(link)].child_joints) {
    const Joint& joint = model.joints[static_cast<std::size_t>(j)];
    if (!joint.movable()) mass += rigid_group_mass(model, joint.child_link);
  }
  return mass;
}

}  // namespace

std::string to_string(JointType type) {
  switch (type) {
    case JointType::revolute:
      return "revolute";
    case JointType::continuous:
      return "continuous";
    case JointType::prismatic:
      return "prismatic";
    case JointType::fixed:
      return "fixed";
  }
  return "unknown";
}

int RobotModel::link_index(const std::string& link_name) const {
  for (std::size_t i = 0; i < links.size(); ++i) {
    if (links[i].name == link_name) return static_cast<int>(i);
  }
  throw std::invalid_argument("robot '" + name + "' has no link '" + link_name + "'");
}

int RobotModel::joint_index(const std::string& joint_name) const {
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == joint_name) return static_cast<int>(i);
  }
  throw std::invalid_argument("robot '" + name + "' has no joint '" + joint_name + "'");
}

namespace {

// urdfdom's model of the text; its console output (the reasons it refuses a file) captured.
urdf::ModelInterfaceSharedPtr parse_with_urdfdom(const std::string& urdf_text) {
  urdf::ModelInterfaceSharedPtr parsed;
  std::string errors;
  {
    const std::lock_guard lock(parser_mutex());
    CapturingOutput capture;
    console_bridge::useOutputHandler(&capture);
    try {
      parsed = urdf::parseURDF(urdf_text);
    } catch (const std::exception& e) {
      capture.errors += e.what();
    }
    console_bridge::restorePreviousOutputHandler();
    errors = capture.errors;
  }
  if (!parsed) {
    throw std::invalid_argument("URDF rejected: " +
                                (errors.empty() ? std::string("malformed file") : errors));
  }
  return parsed;
}

// Each joint's child and parent link told of it; the links must form one tree.
void link_the_tree(RobotModel& model) {
  for (std::size_t j = 0; j < model.joints.size(); ++j) {
    Joint& joint = model.joints[j];
    Link& child = model.links[static_cast<std::size_t>(joint.child_link)];
    if (child.parent_joint >= 0) {
      throw std::invalid_argument("link '" + child.name + "' has two parent joints ('" +
                                  model.joints[static_cast<std::size_t>(child.parent_joint)].name +
                                  "' and '" + joint.name + "'): a loop");
    }
    child.parent_joint = static_cast<int>(j);
    model.links[static_cast<std::size_t>(joint.parent_link)].child_joints.push_back(
        static_cast<int>(j));
  }
  int roots = 0;
  for (std::size_t i = 0; i < model.links.size(); ++i) {
    if (model.links[i].parent_joint < 0) {
      model.root_link = static_cast<int>(i);
      ++roots;
    }
  }
  if (roots != 1)
    throw std::invalid_argument("URDF rejected: the links do not form one tree (a loop)");
  // Every link must be reachable from the root, else a loop hides among the parents.
  for (std::size_t i = 0; i < model.links.size(); ++i) {
    int link = static_cast<int>(i);
    std::size_t steps = 0;
    while (model.links[static_cast<std::size_t>(link)].parent_joint >= 0) {
      link = model
                 .joints[static_cast<std::size_t>(
                     model.links[static_cast<std::size_t>(link)].parent_joint)]
                 .parent_link;
      if (++steps > model.links.size()) {
        throw std::invalid_argument("link '" + model.links[i].name + "' lies on a kinematic loop");
      }
    }
  }
}

// A link a joint moves must weigh something, or the simulation's motor moves nothing.
void check_moving_mass(const RobotModel& model, const RobotLoadOptions& options) {
  for (const Joint& joint : model.joints) {
    if (!joint.movable()) continue;
    if (rigid_group_mass(model, joint.child_link) <= options.min_moving_mass_kg) {
      throw std::invalid_argument("link '" +
                                  model.links[static_cast<std::size_t>(joint.child_link)].name +
                                  "' (moved by joint '" + joint.name + "') has zero mass");
    }
  }
}

}  // namespace

RobotModel parse_robot_model(const std::string& urdf_text, const fs::path& urdf_dir,
                             const RobotLoadOptions& options) {
  check_utf8(urdf_text);
  check_joint_graph(urdf_text);
  const urdf::ModelInterfaceSharedPtr parsed = parse_with_urdfdom(urdf_text);
  // urdfdom links point at their children with shared_ptrs; a URDF with a loop makes a cycle that
  // would leak. Cutting those pointers when done (we read only the name-keyed maps) frees every
  // link and joint.
  struct CutLinkPointers {
    urdf::ModelInterface& m;
    ~CutLinkPointers() {
      for (auto& [name, link] : m.links_) {
        link->child_links.clear();
        link->child_joints.clear();
        link->parent_joint.reset();
      }
    }
  } cut{*parsed};

  RobotModel model;
  model.name = parsed->getName();
  // Links in file-independent (name) order; urdfdom keeps them in a std::map.
  for (const auto& [name, link] : parsed->links_)
    model.links.push_back(convert_link(*link, urdf_dir, options));
  for (const auto& [name, joint] : parsed->joints_)
    model.joints.push_back(convert_joint(*joint, model));
  link_the_tree(model);
  check_moving_mass(model, options);
  return model;
}

RobotModel load_robot_model(const fs::path& urdf_file, const RobotLoadOptions& options) {
  std::ifstream in(urdf_file);
  if (!in) throw std::invalid_argument("URDF '" + urdf_file.string() + "': cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return parse_robot_model(text.str(), urdf_file.parent_path(), options);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("URDF '" + urdf_file.filename().string() + "': " + e.what());
  }
}

}  // namespace easel::sim
