// SessionRecorder::to_glb_bytes: the recorded session as a glTF scene graph and one animation.
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>

#include "easel/sim/recording.hpp"
#include "glb_builder.hpp"
#include "stroke_ribbon.hpp"

namespace easel::sim {
namespace {

using detail::GlbBuilder;
using nlohmann::json;

constexpr const char* kFormat = "easel-recording/1";

struct Key {
  double t = 0.0;
  Eigen::VectorXd q;
};

bool still(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double tolerance) {
  return a.size() == 0 || (a - b).cwiseAbs().maxCoeff() <= tolerance;
}

// The keys of the link animation: drop states inside a still run (its first and last stay), fill
// gaps longer than 1/sample_hz by joint interpolation, and merge keys whose times are equal as
// floats (the accessor must increase strictly).
template <typename State>
std::vector<Key> animation_keys(const std::vector<State>& states, double sample_hz,
                                double tolerance) {
  std::vector<Key> kept;
  const std::size_t n = states.size();
  for (std::size_t i = 0; i < n; ++i) {
    const bool inside_still_run = i > 0 && i + 1 < n &&
                                  still(states[i - 1].q, states[i].q, tolerance) &&
                                  still(states[i].q, states[i + 1].q, tolerance);
    if (!inside_still_run) kept.push_back({states[i].t, states[i].q});
  }
  std::vector<Key> filled;
  for (std::size_t i = 0; i < kept.size(); ++i) {
    if (i > 0 && sample_hz > 0.0 && !still(kept[i - 1].q, kept[i].q, tolerance)) {
      const double gap = kept[i].t - kept[i - 1].t;
      const int extra = static_cast<int>(std::ceil(gap * sample_hz - 1e-9)) - 1;
      for (int k = 1; k <= extra; ++k) {
        const double u = static_cast<double>(k) / (extra + 1);
        filled.push_back({kept[i - 1].t + u * gap, (1.0 - u) * kept[i - 1].q + u * kept[i].q});
      }
    }
    filled.push_back(kept[i]);
  }
  std::vector<Key> out;
  for (auto& key : filled) {
    if (!out.empty() && static_cast<float>(key.t) <= static_cast<float>(out.back().t)) {
      out.back() = std::move(key);
    } else {
      out.push_back(std::move(key));
    }
  }
  return out;
}

// Joint positions for every model joint: the chain's from q, the others (fingers, ...) at 0 within
// their limits.
std::vector<double> model_joint_positions(const Arm& arm, const Eigen::VectorXd& q) {
  std::vector<double> positions(arm.model.joints.size(), 0.0);
  for (std::size_t j = 0; j < arm.model.joints.size(); ++j) {
    const auto& limits = arm.model.joints[j].limits;
    if (arm.model.joints[j].movable()) positions[j] = std::clamp(0.0, limits.lower, limits.upper);
  }
  for (int i = 0; i < arm.chain.dof(); ++i) {
    positions[static_cast<std::size_t>(
        arm.chain.joints()[static_cast<std::size_t>(i)].model_joint)] = q[i];
  }
  return positions;
}

// Whether a chain joint lies between the model root and the link (so the link moves).
std::vector<bool> moving_links(const Arm& arm) {
  std::vector<bool> chain_joint(arm.model.joints.size(), false);
  for (const auto& j : arm.chain.joints())
    chain_joint[static_cast<std::size_t>(j.model_joint)] = true;
  std::vector<bool> moving(arm.model.links.size(), false);
  for (std::size_t l = 0; l < arm.model.links.size(); ++l) {
    for (int j = arm.model.links[l].parent_joint; j >= 0;
         j = arm.model
                 .links[static_cast<std::size_t>(
                     arm.model.joints[static_cast<std::size_t>(j)].parent_link)]
                 .parent_joint) {
      if (chain_joint[static_cast<std::size_t>(j)]) moving[l] = true;
    }
  }
  return moving;
}

std::string colour_key(const Eigen::Vector4d& rgba, bool double_sided) {
  std::string key;
  for (int i = 0; i < 4; ++i)
    key += std::to_string(rgba[i]) + ",";
  return key + (double_sided ? "2" : "1");
}

class SceneWriter {
 public:
  explicit SceneWriter(GlbBuilder& glb) : glb_(glb) {}

  int material(const std::string& name, const Eigen::Vector4d& rgba, bool double_sided = false) {
    const std::string key = colour_key(rgba, double_sided);
    if (auto it = materials_.find(key); it != materials_.end()) return it->second;
    json m = {{"name", name},
              {"pbrMetallicRoughness",
               {{"baseColorFactor", {rgba[0], rgba[1], rgba[2], rgba[3]}},
                {"metallicFactor", 0.0},
                {"roughnessFactor", 0.8}}}};
    if (rgba[3] < 1.0) m["alphaMode"] = "BLEND";
    if (double_sided) m["doubleSided"] = true;
    return materials_[key] = glb_.add_material(std::move(m));
  }

  int node(const std::string& name, const Eigen::Isometry3d& pose, int mesh = -1) {
    json n = {{"name", name}};
    detail::set_trs(n, pose);
    if (mesh >= 0) n["mesh"] = mesh;
    return glb_.add_node(std::move(n));
  }

  void attach(int parent, int child) { glb_.node(parent)["children"].push_back(child); }

 private:
  GlbBuilder& glb_;
  std::map<std::string, int> materials_;
};

Eigen::Isometry3d translation(const Eigen::Vector3d& t) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = t;
  return p;
}

// glTF is +Y up; the studio is +Z up: a quarter turn about x takes z to y.
Eigen::Isometry3d z_up_to_y_up() {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() =
      Eigen::AngleAxisd(-std::numbers::pi / 2.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return p;
}

struct Sampler {
  int input = -1;
  int output = -1;
  const char* interpolation = "LINEAR";
};

// The props' meshes, loaded once by the recorder.
struct PropMeshes {
  const TriangleMesh& table;
  const TriangleMesh& pot;
  const TriangleMesh& cup;
};

// One recording being written: the glTF, its scene graph and its animation's channels.
struct GlbSession {
  GlbBuilder glb;
  SceneWriter w{glb};
  json channels = json::array();
  json samplers = json::array();

  void add_channel(int node, const char* path, Sampler s) {
    samplers.push_back(
        {{"input", s.input}, {"output", s.output}, {"interpolation", s.interpolation}});
    channels.push_back(
        {{"sampler", samplers.size() - 1}, {"target", {{"node", node}, {"path", path}}}});
  }

  // Appearing at t: scale 0 then 1 from t on (STEP). Static scale stays 1 (the finished state).
  void appear_at(int node, double t) {
    const auto tf = static_cast<float>(t);
    if (tf <= 0.0f) {
      add_channel(node, "scale",
                  {glb.add_floats({0.0f}, 1, GlbBuilder::Target::none),
                   glb.add_floats({1.0f, 1.0f, 1.0f}, 3, GlbBuilder::Target::none), "STEP"});
      return;
    }
    add_channel(node, "scale",
                {glb.add_floats({0.0f, tf}, 1, GlbBuilder::Target::none),
                 glb.add_floats({0.0f, 0.0f, 0.0f, 1.0f, 1.0f, 1.0f}, 3, GlbBuilder::Target::none),
                 "STEP"});
  }
};

// A link's pose at every key as glTF translation and rotation channels.
void add_link_animation(GlbSession& g, int link_node, const std::vector<Eigen::Isometry3d>& poses,
                        int time_accessor) {
  std::vector<float> t;
  std::vector<float> r;
  Eigen::Quaterniond previous = Eigen::Quaterniond::Identity();
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const Eigen::Isometry3d& p = poses[k];
    for (int i = 0; i < 3; ++i)
      t.push_back(static_cast<float>(p.translation()[i]));
    Eigen::Quaterniond q(p.rotation());
    // Neighbouring keys on the same hemisphere, so the viewer's slerp takes the short way.
    if (k > 0 && q.dot(previous) < 0.0) q.coeffs() *= -1.0;
    previous = q;
    const Eigen::Vector4f c = q.coeffs().cast<float>().normalized();  // x, y, z, w
    for (int i = 0; i < 4; ++i)
      r.push_back(c[i]);
  }
  g.add_channel(link_node, "translation",
                {time_accessor, g.glb.add_floats(t, 3, GlbBuilder::Target::none)});
  g.add_channel(link_node, "rotation",
                {time_accessor, g.glb.add_floats(r, 4, GlbBuilder::Target::none)});
}

// The arm: one node per link with visuals, its visuals as children, poses from FK at each key.
void write_arm(GlbSession& g, const Arm& arm, const std::vector<Key>& keys,
               const RecorderOptions& options, int studio) {
  std::vector<std::vector<Eigen::Isometry3d>> poses;  // [key][link], in the model root's frame
  poses.reserve(keys.size());
  for (const auto& key : keys)
    poses.push_back(link_poses(arm.model, model_joint_positions(arm, key.q)));
  const int base_link = arm.model.link_index(arm.chain.base_link());
  const Eigen::Isometry3d root_in_world =
      arm.base_pose * poses.back()[static_cast<std::size_t>(base_link)].inverse();
  const int arm_node = g.w.node("arm", root_in_world);
  g.w.attach(studio, arm_node);
  const std::vector<bool> moving = moving_links(arm);
  std::vector<float> key_times;
  for (const auto& key : keys)
    key_times.push_back(static_cast<float>(key.t));
  int time_accessor = -1;
  for (std::size_t l = 0; l < arm.model.links.size(); ++l) {
    const Link& link = arm.model.links[l];
    if (link.visuals.empty()) continue;
    const int link_node = g.w.node("link_" + link.name, poses.back()[l]);
    g.w.attach(arm_node, link_node);
    for (std::size_t k = 0; k < link.visuals.size(); ++k) {
      const Geometry& visual = link.visuals[k];
      const std::string name = "visual_" + link.name + "_" + std::to_string(k);
      const int mesh = g.glb.add_mesh(name, shape_mesh(visual.shape, options.tessellation),
                                      g.w.material(name, visual.rgba));
      g.w.attach(link_node, g.w.node(name, visual.origin, mesh));
    }
    if (!moving[l]) continue;
    std::vector<Eigen::Isometry3d> link_path;
    link_path.reserve(keys.size());
    for (const auto& at_key : poses)
      link_path.push_back(at_key[l]);
    if (time_accessor < 0) {
      time_accessor = g.glb.add_floats(key_times, 1, GlbBuilder::Target::none);
    }
    add_link_animation(g, link_node, link_path, time_accessor);
  }
}

// The canvas: a board whose top face is the painting surface (canvas z = 0), and the painting's
// picture on it from the session's end.
void write_canvas(GlbSession& g, const CanvasPlacement& canvas,
                  const std::vector<std::uint8_t>& png, const RecorderOptions& options,
                  double duration, int studio) {
  const Eigen::Vector3d board(canvas.width_mm / 1000.0, canvas.height_mm / 1000.0,
                              canvas.thickness_mm / 1000.0);
  const int canvas_node = g.w.node("canvas", canvas.pose);
  g.w.attach(studio, canvas_node);
  g.w.attach(canvas_node,
             g.w.node("canvas_board", translation(0.5 * board),
                      g.glb.add_mesh("canvas_board", shape_mesh(BoxShape{board}),
                                     g.w.material("canvas", {0.96, 0.95, 0.92, 1.0}))));
  if (!png.empty()) {
    // A quad just above the strokes (canvas z points into the board, so "above" is negative z).
    const double z = -options.canvas_image_lift_mm / 1000.0;
    TriangleMesh quad;
    quad.vertices = {
        {0.0, 0.0, z}, {board.x(), 0.0, z}, {0.0, board.y(), z}, {board.x(), board.y(), z}};
    quad.triangles = {{0, 2, 1}, {1, 2, 3}};
    const std::vector<Eigen::Vector2f> uv = {
        {0.0f, 0.0f}, {1.0f, 0.0f}, {0.0f, 1.0f}, {1.0f, 1.0f}};
    const int image = g.glb.add_image(png, "image/png");
    g.glb.root()["samplers"] = json::array({{{"magFilter", 9729}, {"minFilter", 9729}}});
    g.glb.root()["textures"] = json::array({{{"sampler", 0}, {"source", image}}});
    const int material = g.glb.add_material({{"name", "canvas_image"},
                                             {"doubleSided", true},
                                             {"pbrMetallicRoughness",
                                              {{"baseColorTexture", {{"index", 0}}},
                                               {"metallicFactor", 0.0},
                                               {"roughnessFactor", 0.9}}}});
    const int node = g.w.node("canvas_image", Eigen::Isometry3d::Identity(),
                              g.glb.add_mesh("canvas_image", quad, material, uv));
    g.w.attach(canvas_node, node);
    g.appear_at(node, duration);
  }
}

// The props: table, paint pots (with their paint), water cup (with water).
void write_props(GlbSession& g, const Scene& scene, const PropMeshes& meshes,
                 const RecorderOptions& options, int studio) {
  g.w.attach(studio, g.w.node("table", Eigen::Isometry3d::Identity(),
                              g.glb.add_mesh("table", meshes.table,
                                             g.w.material("table", {0.55, 0.42, 0.30, 1.0}))));
  const int pot_mesh =
      g.glb.add_mesh("paint_pot", meshes.pot, g.w.material("pot", {0.85, 0.85, 0.87, 1.0}));
  const TriangleMesh paint_disc =
      shape_mesh(CylinderShape{0.9 * scene.pot.radius_mm / 1000.0, 0.001}, options.tessellation);
  for (const PaintPot& pot : scene.paint_pots) {
    const std::string name = "paint_pot_" + std::to_string(pot.colour);
    const int node = g.w.node(name, translation(pot.position_m), pot_mesh);
    g.w.attach(studio, node);
    const std::string paint = "paint_" + std::to_string(pot.colour);
    // Each pot's paint gets its own colour, so its own mesh primitive.
    const int disc_mesh = g.glb.add_mesh(
        paint, paint_disc, g.w.material(paint, {pot.rgb[0], pot.rgb[1], pot.rgb[2], 1.0}));
    g.w.attach(node, g.w.node(paint, translation({0.0, 0.0, 0.6 * scene.pot.depth_mm / 1000.0}),
                              disc_mesh));
  }
  const int cup = g.w.node(
      "water_cup", translation(scene.water_cup.position_m),
      g.glb.add_mesh("water_cup", meshes.cup, g.w.material("cup", {0.80, 0.86, 0.92, 1.0})));
  g.w.attach(studio, cup);
  g.w.attach(cup,
             g.w.node("water", translation({0.0, 0.0, 0.6 * scene.water_cup.depth_mm / 1000.0}),
                      g.glb.add_mesh(
                          "water",
                          shape_mesh(CylinderShape{0.9 * scene.water_cup.radius_mm / 1000.0, 0.001},
                                     options.tessellation),
                          g.w.material("water", {0.55, 0.70, 0.90, 1.0}))));
}

// The strokes: ribbons in the canvas frame, each appearing when it was painted.
int write_strokes(GlbSession& g, const std::vector<RecordedStroke>& recorded,
                  const Eigen::Isometry3d& canvas_pose, const RecorderOptions& options) {
  const int strokes = g.w.node("strokes", z_up_to_y_up());
  for (std::size_t i = 0; i < recorded.size(); ++i) {
    const RecordedStroke& s = recorded[i];
    const std::string name = "stroke_" + std::to_string(i);
    std::vector<detail::Footprint> footprints;
    for (std::size_t k = 0; k < s.path_mm.size(); ++k) {
      footprints.push_back({s.path_mm[k].x_mm, s.path_mm[k].y_mm,
                            s.radius_mm.empty() ? 0.5 * s.width_mm : s.radius_mm[k]});
    }
    const TriangleMesh ribbon =
        detail::stroke_mesh(footprints, options.stroke_lift_mm, options.stroke_simplify_mm);
    const int node =
        g.w.node(name, canvas_pose,
                 g.glb.add_mesh(name, ribbon,
                                g.w.material("paint", {s.rgb[0], s.rgb[1], s.rgb[2], 1.0},
                                             /*double_sided=*/true)));
    g.glb.node(node)["extras"] = {{"planned_stroke", s.planned_stroke}, {"width_mm", s.width_mm}};
    g.w.attach(strokes, node);
    g.appear_at(node, s.time_s);
  }
  return strokes;
}

}  // namespace

std::vector<std::uint8_t> SessionRecorder::to_glb_bytes() const {
  if (states_.empty()) {
    throw std::invalid_argument(
        "SessionRecorder::to_glb_bytes: no state recorded (add_state at least once)");
  }
  GlbSession g;
  const double duration = duration_s();
  const int studio = g.w.node("studio", z_up_to_y_up());
  write_arm(g, arm_, animation_keys(states_, options_.sample_hz, options_.still_tolerance),
            options_, studio);
  write_canvas(g, scene_.canvas, canvas_png_, options_, duration, studio);
  if (options_.include_props) {
    write_props(g, scene_, {table_mesh_, pot_mesh_, cup_mesh_}, options_, studio);
  }
  const int strokes = write_strokes(g, strokes_, scene_.canvas.pose, options_);

  json& root = g.glb.root();
  root["asset"] = {
      {"version", "2.0"},
      {"generator", "easel sim::SessionRecorder"},
      {"extras",
       {{"easel",
         {{"format", kFormat}, {"strokes_executed", strokes_.size()}, {"duration_s", duration}}}}}};
  root["scene"] = 0;
  root["scenes"] = json::array({{{"name", "session"}, {"nodes", {studio, strokes}}}});
  if (!g.channels.empty()) {
    root["animations"] =
        json::array({{{"name", "session"}, {"channels", g.channels}, {"samplers", g.samplers}}});
  }
  return g.glb.finish();
}

}  // namespace easel::sim
