#include "easel/sim/scene.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "easel/core/json_fields.hpp"
#include "easel/core/json_reader.hpp"

namespace easel::sim {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

double number(const json& j, const std::string& where) {
  if (!j.is_number()) {
    throw std::invalid_argument(where + ": expected a number");
  }
  const double v = j.get<double>();
  if (!std::isfinite(v)) {
    throw std::invalid_argument(where + ": not finite");
  }
  return v;
}

double positive(const json& j, const std::string& where) {
  const double v = number(j, where);
  if (v <= 0.0) {
    throw std::invalid_argument(where + ": must be positive");
  }
  return v;
}

std::string text(const json& j, const std::string& where) {
  if (!j.is_string() || j.get<std::string>().empty()) {
    throw std::invalid_argument(where + ": expected a non-empty string");
  }
  return j.get<std::string>();
}

template <int N>
Eigen::Matrix<double, N, 1> vector_of(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != N) {
    throw std::invalid_argument(where + ": expected an array of " + std::to_string(N) + " numbers");
  }
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) {
    v[i] = number(j[static_cast<std::size_t>(i)], where);
  }
  return v;
}

Eigen::Isometry3d pose_of(const json& j, const std::string& where) {
  core::require_only_fields(j, {"xyz_m", "rpy_rad"}, where);
  const Eigen::Vector3d xyz =
      vector_of<3>(core::required_field(j, "xyz_m", where), where + ".xyz_m");
  const Eigen::Vector3d rpy = j.contains("rpy_rad")
                                  ? vector_of<3>(j.at("rpy_rad"), where + ".rpy_rad")
                                  : Eigen::Vector3d::Zero();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = xyz;
  t.linear() = (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return t;
}

fs::path path_of(const json& j, const std::string& where, const fs::path& base_dir) {
  const fs::path p = text(j, where);
  return p.is_absolute() ? p : (base_dir / p).lexically_normal();
}

ToolMount tool_of(const json& j, const std::string& where, const fs::path& base_dir) {
  core::require_only_fields(j, {"mount_link", "mount_pose", "tcp_mm", "mesh"}, where);
  ToolMount tool;
  tool.mount_link = text(core::required_field(j, "mount_link", where), where + ".mount_link");
  if (j.contains("mount_pose")) {
    tool.mount_pose = pose_of(j.at("mount_pose"), where + ".mount_pose");
  }
  if (j.contains("tcp_mm")) {
    tool.tcp_mm = positive(j.at("tcp_mm"), where + ".tcp_mm");
    if (tool.tcp_mm > 1000.0) {
      throw std::invalid_argument(where + ".tcp_mm: above 1000 mm");
    }
  }
  if (j.contains("mesh")) {
    tool.mesh = path_of(j.at("mesh"), where + ".mesh", base_dir);
  }
  return tool;
}

Container container_of(const json& j, const std::string& where, const fs::path& base_dir,
                       bool with_position) {
  if (with_position) {
    core::require_only_fields(j, {"mesh", "position_m", "radius_mm", "depth_mm"}, where);
  } else {
    core::require_only_fields(j, {"mesh", "radius_mm", "depth_mm"}, where);
  }
  Container c;
  if (j.contains("mesh")) {
    c.mesh = path_of(j.at("mesh"), where + ".mesh", base_dir);
  }
  if (with_position) {
    c.position_m =
        vector_of<3>(core::required_field(j, "position_m", where), where + ".position_m");
  }
  if (j.contains("radius_mm")) {
    c.radius_mm = positive(j.at("radius_mm"), where + ".radius_mm");
  }
  if (j.contains("depth_mm")) {
    c.depth_mm = positive(j.at("depth_mm"), where + ".depth_mm");
  }
  return c;
}

}  // namespace

robot::CanvasCalibration CanvasPlacement::frame_mm() const {
  robot::CanvasCalibration frame;
  frame.origin_mm = pose.translation() * 1000.0;
  frame.axes = pose.linear();
  return frame;
}

Eigen::Vector3d CanvasPlacement::to_world(const planning::ToolPoint& p) const {
  return frame_mm().to_base(p.x_mm, p.y_mm, p.z_mm) / 1000.0;
}

planning::ToolPoint CanvasPlacement::to_canvas(const Eigen::Vector3d& world) const {
  const Eigen::Vector3d c = frame_mm().to_canvas(world * 1000.0);
  return {c.x(), c.y(), c.z()};
}

const PaintPot& Scene::pot_for(int colour) const {
  for (const auto& p : paint_pots) {
    if (p.colour == colour) {
      return p;
    }
  }
  throw std::invalid_argument("scene has no paint pot for colour " + std::to_string(colour));
}

namespace {

// The scene's sections, each read into `scene` (`w` is "scene").
void read_arm(const json& root, const fs::path& base_dir, const std::string& w, Scene& scene) {
  const json& arm = core::required_field(root, "arm", w);
  core::require_only_fields(arm, {"urdf", "base_link", "tool_link", "base_pose", "home_joints_rad"},
                            w + ".arm");
  scene.arm.urdf =
      path_of(core::required_field(arm, "urdf", w + ".arm"), w + ".arm.urdf", base_dir);
  scene.arm.base_link =
      text(core::required_field(arm, "base_link", w + ".arm"), w + ".arm.base_link");
  if (root.contains("tool")) {
    scene.tool = tool_of(root.at("tool"), w + ".tool", base_dir);
    if (arm.contains("tool_link")) {
      throw std::invalid_argument(w + ".arm.tool_link: not with " + w +
                                  ".tool (the mounted tool's tip is the tool link)");
    }
    scene.arm.tool_link = kToolTipLink;
  } else {
    scene.arm.tool_link =
        text(core::required_field(arm, "tool_link", w + ".arm"), w + ".arm.tool_link");
  }
  if (arm.contains("base_pose")) {
    scene.arm.base_pose = pose_of(arm.at("base_pose"), w + ".arm.base_pose");
  }
  if (arm.contains("home_joints_rad")) {
    const json& home = arm.at("home_joints_rad");
    if (!home.is_array()) {
      throw std::invalid_argument(w + ".arm.home_joints_rad: expected an array");
    }
    for (const auto& v : home) {
      scene.arm.home_joints_rad.push_back(number(v, w + ".arm.home_joints_rad"));
    }
  }
}

void read_table(const json& root, const fs::path& base_dir, const std::string& w, Scene& scene) {
  if (!root.contains("table")) return;
  const json& t = root.at("table");
  core::require_only_fields(t, {"mesh", "top_height_m", "size_m"}, w + ".table");
  if (t.contains("mesh")) {
    scene.table.mesh = path_of(t.at("mesh"), w + ".table.mesh", base_dir);
  }
  if (t.contains("top_height_m")) {
    scene.table.top_height_m = number(t.at("top_height_m"), w + ".table.top_height_m");
  }
  if (t.contains("size_m")) {
    scene.table.size_m = vector_of<2>(t.at("size_m"), w + ".table.size_m");
    if ((scene.table.size_m.array() <= 0.0).any()) {
      throw std::invalid_argument(w + ".table.size_m: must be positive");
    }
  }
}

void read_canvas(const json& root, const std::string& w, Scene& scene) {
  const json& canvas = core::required_field(root, "canvas", w);
  const std::string wc = w + ".canvas";
  core::require_only_fields(canvas, {"pose", "width_mm", "height_mm", "thickness_mm"}, wc);
  scene.canvas.pose = pose_of(core::required_field(canvas, "pose", wc), wc + ".pose");
  scene.canvas.width_mm = positive(core::required_field(canvas, "width_mm", wc), wc + ".width_mm");
  scene.canvas.height_mm =
      positive(core::required_field(canvas, "height_mm", wc), wc + ".height_mm");
  if (canvas.contains("thickness_mm")) {
    scene.canvas.thickness_mm = positive(canvas.at("thickness_mm"), wc + ".thickness_mm");
  }
}

void read_paint_pots(const json& root, const std::string& w, Scene& scene) {
  const json& pots = core::required_field(root, "paint_pots", w);
  if (!pots.is_array() || pots.empty()) {
    throw std::invalid_argument(w + ".paint_pots: expected a non-empty array");
  }
  std::set<int> colours;
  for (std::size_t i = 0; i < pots.size(); ++i) {
    const std::string wp = w + ".paint_pots[" + std::to_string(i) + "]";
    core::require_only_fields(pots[i], {"colour", "rgb", "position_m"}, wp);
    PaintPot pot;
    const auto colour = core::fitting_integer<int>(core::required_field(pots[i], "colour", wp));
    if (!colour || *colour < 0) {
      throw std::invalid_argument(wp + ".colour: expected a non-negative integer");
    }
    pot.colour = *colour;
    if (!colours.insert(pot.colour).second) {
      throw std::invalid_argument(wp + ".colour: colour " + std::to_string(pot.colour) +
                                  " has two pots");
    }
    pot.rgb = vector_of<3>(core::required_field(pots[i], "rgb", wp), wp + ".rgb");
    if ((pot.rgb.array() < 0.0).any() || (pot.rgb.array() > 1.0).any()) {
      throw std::invalid_argument(wp + ".rgb: components must lie in [0, 1]");
    }
    pot.position_m =
        vector_of<3>(core::required_field(pots[i], "position_m", wp), wp + ".position_m");
    scene.paint_pots.push_back(pot);
  }
}

}  // namespace

Scene parse_scene(const std::string& json_text, const fs::path& base_dir) {
  json root;
  try {
    root = core::read_json(json_text, {.max_bytes = 1 << 20, .max_depth = 8});
  } catch (const core::JsonError& e) {
    throw std::invalid_argument(std::string("scene: not valid JSON: ") + e.what());
  }
  const std::string w = "scene";
  core::require_only_fields(
      root, {"arm", "tool", "table", "canvas", "paint_pots", "pot", "water_cup"}, w);
  Scene scene;
  read_arm(root, base_dir, w, scene);
  read_table(root, base_dir, w, scene);
  read_canvas(root, w, scene);
  read_paint_pots(root, w, scene);
  if (root.contains("pot")) {
    scene.pot = container_of(root.at("pot"), w + ".pot", base_dir, false);
  }
  scene.water_cup =
      container_of(core::required_field(root, "water_cup", w), w + ".water_cup", base_dir, true);
  return scene;
}

Scene load_scene(const fs::path& scene_file) {
  std::ifstream in(scene_file);
  if (!in) {
    throw std::invalid_argument("scene '" + scene_file.string() + "': cannot open file");
  }
  std::ostringstream s;
  s << in.rdbuf();
  return parse_scene(s.str(), scene_file.parent_path());
}

}  // namespace easel::sim
