#include "easel/sim/recording.hpp"

#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>
#include <system_error>
#include <variant>

namespace easel::sim {
namespace {

void require_finite_non_negative(double v, const std::string& field) {
  if (!std::isfinite(v) || v < 0.0) {
    throw std::invalid_argument(field + ": must be finite and >= 0, got " + std::to_string(v));
  }
}

TriangleMesh table_mesh(const TablePlacement& t, const TessellationOptions& tess) {
  if (!t.mesh.empty()) {
    return load_mesh(t.mesh);
  }
  constexpr double kThickness = 0.03;
  TriangleMesh m =
      shape_mesh(BoxShape{Eigen::Vector3d(t.size_m.x(), t.size_m.y(), kThickness)}, tess);
  for (auto& v : m.vertices) {
    v.z() += t.top_height_m - kThickness / 2.0;
  }
  return m;
}

bool has_unloaded_visual(const RobotModel& model) {
  for (const auto& link : model.links) {
    for (const auto& g : link.visuals) {
      if (const auto* m = std::get_if<MeshShape>(&g.shape);
          m != nullptr && m->mesh.vertices.empty()) {
        return true;
      }
    }
  }
  return false;
}

// The visuals of `model` with their meshes, read again from the URDF (and the scene's tool).
void load_visuals(RobotModel& model, const Scene& scene, RobotLoadOptions options) {
  options.load_visual_meshes = true;
  options.load_collision_meshes = false;
  const RobotModel full = load_scene_robot(scene, options);
  const std::filesystem::path& urdf = scene.arm.urdf;
  for (auto& link : model.links) {
    const Link& source = full.links[static_cast<std::size_t>(full.link_index(link.name))];
    if (source.visuals.size() != link.visuals.size()) {
      throw std::invalid_argument("SessionRecorder: link '" + link.name + "' of " + urdf.string() +
                                  " has other visuals than the arm given");
    }
    link.visuals = source.visuals;
  }
}

}  // namespace

SessionRecorder::SessionRecorder(const Scene& scene, const Arm& arm, RecorderOptions options)
    : scene_(scene), arm_(arm), options_(std::move(options)) {
  require_finite_non_negative(options_.sample_hz, "RecorderOptions.sample_hz");
  require_finite_non_negative(options_.still_tolerance, "RecorderOptions.still_tolerance");
  require_finite_non_negative(options_.stroke_lift_mm, "RecorderOptions.stroke_lift_mm");
  require_finite_non_negative(options_.stroke_simplify_mm, "RecorderOptions.stroke_simplify_mm");
  require_finite_non_negative(options_.canvas_image_lift_mm,
                              "RecorderOptions.canvas_image_lift_mm");
  if (has_unloaded_visual(arm_.model)) {
    load_visuals(arm_.model, scene_, options_.visual_load);
  }
  // Validates the tessellation options too.
  (void)shape_mesh(SphereShape{1.0}, options_.tessellation);
  if (options_.include_props) {
    table_mesh_ = table_mesh(scene_.table, options_.tessellation);
    pot_mesh_ = container_mesh(scene_.pot, options_.tessellation);
    cup_mesh_ = container_mesh(scene_.water_cup, options_.tessellation);
  }
}

void SessionRecorder::add_state(double t_s, const Eigen::VectorXd& joints_chain_order) {
  if (!std::isfinite(t_s) || t_s < 0.0) {
    throw std::invalid_argument("SessionRecorder::add_state: t_s must be finite and >= 0, got " +
                                std::to_string(t_s));
  }
  if (joints_chain_order.size() != arm_.chain.dof()) {
    throw std::invalid_argument("SessionRecorder::add_state: joints: expected " +
                                std::to_string(arm_.chain.dof()) + " values (chain order), got " +
                                std::to_string(joints_chain_order.size()));
  }
  if (!joints_chain_order.allFinite()) {
    throw std::invalid_argument("SessionRecorder::add_state: joints: non-finite value at t_s = " +
                                std::to_string(t_s));
  }
  if (!states_.empty() && t_s < states_.back().t) {
    throw std::invalid_argument("SessionRecorder::add_state: t_s = " + std::to_string(t_s) +
                                " is before the previous state's " +
                                std::to_string(states_.back().t));
  }
  if (!states_.empty() && t_s == states_.back().t) {
    states_.back().q = joints_chain_order;
    return;
  }
  states_.push_back({t_s, joints_chain_order});
}

int SessionRecorder::add_stroke(double t_s, std::vector<planning::ToolPoint> canvas_polyline_mm,
                                double width_mm, const Eigen::Vector3d& rgb, int planned_stroke) {
  RecordedStroke stroke;
  stroke.time_s = t_s;
  stroke.path_mm = std::move(canvas_polyline_mm);
  stroke.width_mm = width_mm;
  stroke.rgb = rgb;
  stroke.planned_stroke = planned_stroke;
  return add_stroke(std::move(stroke));
}

int SessionRecorder::add_stroke(RecordedStroke stroke) {
  const std::string where =
      "SessionRecorder::add_stroke (stroke " + std::to_string(strokes_.size()) + "): ";
  if (!std::isfinite(stroke.time_s) || stroke.time_s < 0.0) {
    throw std::invalid_argument(where + "t_s must be finite and >= 0, got " +
                                std::to_string(stroke.time_s));
  }
  if (!strokes_.empty() && stroke.time_s < strokes_.back().time_s) {
    throw std::invalid_argument(
        where + "t_s = " + std::to_string(stroke.time_s) + " is before the previous stroke's " +
        std::to_string(strokes_.back().time_s) + " (strokes come in painting order)");
  }
  if (stroke.path_mm.empty()) {
    throw std::invalid_argument(where + "canvas_polyline_mm is empty");
  }
  for (std::size_t i = 0; i < stroke.path_mm.size(); ++i) {
    const auto& p = stroke.path_mm[i];
    if (!std::isfinite(p.x_mm) || !std::isfinite(p.y_mm) || !std::isfinite(p.z_mm)) {
      throw std::invalid_argument(where + "canvas_polyline_mm[" + std::to_string(i) +
                                  "] is not finite");
    }
  }
  if (!std::isfinite(stroke.width_mm) || stroke.width_mm <= 0.0) {
    throw std::invalid_argument(where + "width_mm must be positive, got " +
                                std::to_string(stroke.width_mm));
  }
  if (!stroke.rgb.allFinite() || stroke.rgb.minCoeff() < 0.0 || stroke.rgb.maxCoeff() > 1.0) {
    throw std::invalid_argument(where + "rgb must lie in [0, 1]");
  }
  if (!stroke.radius_mm.empty() && stroke.radius_mm.size() != stroke.path_mm.size()) {
    throw std::invalid_argument(where + "radius_mm has " + std::to_string(stroke.radius_mm.size()) +
                                " values for " + std::to_string(stroke.path_mm.size()) +
                                " path points");
  }
  for (const double r : stroke.radius_mm) {
    if (!std::isfinite(r) || r <= 0.0) {
      throw std::invalid_argument(where + "radius_mm values must be positive");
    }
  }
  strokes_.push_back(std::move(stroke));
  return static_cast<int>(strokes_.size()) - 1;
}

void SessionRecorder::set_canvas_image(const cv::Mat& bgr) {
  if (bgr.empty()) {
    throw std::invalid_argument("SessionRecorder::set_canvas_image: empty image");
  }
  if (bgr.depth() != CV_8U || (bgr.channels() != 1 && bgr.channels() != 3)) {
    throw std::invalid_argument(
        "SessionRecorder::set_canvas_image: expected 8-bit BGR or grey, got type " +
        std::to_string(bgr.type()));
  }
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", bgr, png)) {
    throw std::runtime_error("SessionRecorder::set_canvas_image: PNG encoding failed");
  }
  canvas_png_ = std::move(png);
}

double SessionRecorder::last_state_time_s() const {
  return states_.empty() ? 0.0 : states_.back().t;
}

double SessionRecorder::duration_s() const {
  return std::max(last_state_time_s(), strokes_.empty() ? 0.0 : strokes_.back().time_s);
}

void SessionRecorder::write_glb(const std::filesystem::path& path) const {
  const std::vector<std::uint8_t> bytes = to_glb_bytes();
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      throw std::runtime_error("SessionRecorder::write_glb: cannot write " + tmp.string());
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("SessionRecorder::write_glb: cannot move the recording to " +
                             path.string());
  }
}

}  // namespace easel::sim
