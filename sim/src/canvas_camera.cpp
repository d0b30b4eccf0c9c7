#include "easel/sim/canvas_camera.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "easel/sim/studio_render.hpp"

namespace easel::sim {
namespace {

// A flat quad in the canvas plane, `lift` towards the viewer (canvas z points into the canvas),
// over the canvas-mm rectangle r, uv covering the whole image.
TriangleMesh quad(const cv::Rect2d& r, double lift_mm, std::vector<Eigen::Vector2d>& uv) {
  TriangleMesh m;
  const double z = -lift_mm / 1000.0;
  for (const auto& [x, y] : {std::pair{r.x, r.y},
                             {r.x + r.width, r.y},
                             {r.x + r.width, r.y + r.height},
                             {r.x, r.y + r.height}}) {
    m.vertices.emplace_back(x / 1000.0, y / 1000.0, z);
  }
  uv = {{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}, {0.0, 1.0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

}  // namespace

perception::CanvasMarkerLayout canvas_marker_layout(const Scene& scene,
                                                    perception::CanvasMarkerLayout base) {
  base.canvas_width_mm = scene.canvas.width_mm;
  base.canvas_height_mm = scene.canvas.height_mm;
  base.validate();
  return base;
}

CanvasDressing dress_canvas(Renderer& renderer, const Scene& scene,
                            const perception::CanvasMarkerLayout& layout, const cv::Mat& canvas_bgr,
                            std::uint32_t first_id, const CanvasDressingOptions& options) {
  layout.validate();
  if (!(options.lift_mm > 0.0) || !(options.marker_px_per_mm >= 1.0)) {
    throw std::invalid_argument(
        "CanvasDressingOptions: lift_mm must be positive and marker_px_per_mm >= 1");
  }
  if (first_id == 0) throw std::invalid_argument("dress_canvas: first_id 0 is the background");
  CanvasDressing out;
  std::vector<Eigen::Vector2d> uv;
  std::uint32_t id = first_id;
  const TriangleMesh surface =
      quad({0.0, 0.0, scene.canvas.width_mm, scene.canvas.height_mm}, options.lift_mm, uv);
  out.surface = renderer.add_textured_mesh(surface, uv, canvas_bgr, id, scene.canvas.pose);
  out.surface_id = id++;
  for (int c = 0; c < 4; ++c) {
    const auto corner = static_cast<perception::CanvasCorner>(c);
    const TriangleMesh tile = quad(layout.tile_mm(corner), options.lift_mm, uv);
    out.markers[static_cast<std::size_t>(c)] = renderer.add_textured_mesh(
        tile, uv, perception::draw_marker_tile(layout, corner, options.marker_px_per_mm), id,
        scene.canvas.pose);
    out.marker_ids[static_cast<std::size_t>(c)] = id++;
  }
  out.last_id = id - 1;
  return out;
}

void show_canvas(Renderer& renderer, const CanvasDressing& dressing, const cv::Mat& canvas_bgr) {
  renderer.set_texture(dressing.surface, canvas_bgr);
}

Camera canvas_camera(const Scene& scene, const CanvasCameraOptions& o,
                     const perception::CanvasMarkerLayout& layout) {
  if (o.width <= 0 || o.height <= 0) {
    throw std::invalid_argument("CanvasCameraOptions.width/height: must be positive");
  }
  if (!(o.distance_m > 0.0) || !std::isfinite(o.distance_m)) {
    throw std::invalid_argument("CanvasCameraOptions.distance_m: must be positive");
  }
  if (!(std::abs(o.tilt_deg) < 80.0)) {
    throw std::invalid_argument("CanvasCameraOptions.tilt_deg: must lie in (-80, 80)");
  }
  if (!(o.fill > 0.0 && o.fill <= 1.0)) {
    throw std::invalid_argument("CanvasCameraOptions.fill: must lie in (0, 1]");
  }
  const double w = scene.canvas.width_mm / 1000.0;
  const double h = scene.canvas.height_mm / 1000.0;
  const double t = o.tilt_deg * M_PI / 180.0;
  const Eigen::Isometry3d& canvas = scene.canvas.pose;
  const Eigen::Vector3d centre = canvas * Eigen::Vector3d(w / 2, h / 2, 0.0);
  const Eigen::Vector3d eye = canvas * Eigen::Vector3d(w / 2, h / 2 + o.distance_m * std::sin(t),
                                                       -o.distance_m * std::cos(t));
  Camera cam;
  cam.pose = look_at(eye, centre, -(canvas.linear() * Eigen::Vector3d::UnitY()));
  const double border = 2.0 * (layout.gap_mm + layout.marker_size_mm + layout.margin_mm) / 1000.0;
  const double f =
      o.fill * o.distance_m * std::min(o.width / (w + border), o.height / (h + border));
  cam.intrinsics = {o.width, o.height, f, f, (o.width - 1) / 2.0, (o.height - 1) / 2.0};
  return cam;
}

perception::CameraModel camera_model(const Camera& camera) {
  const auto& k = camera.intrinsics;
  perception::CameraModel m;
  m.K = cv::Matx33d(k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0);
  return m;
}

TrueCanvasPose true_canvas_pose(const Scene& scene, const Camera& camera) {
  const Eigen::Isometry3d t = camera.pose.inverse() * scene.canvas.pose;
  return {t.linear(), 1000.0 * t.translation()};
}

CanvasCamera::CanvasCamera(const Scene& scene, CanvasCameraOptions camera,
                           perception::CanvasMarkerLayout markers)
    : layout_(canvas_marker_layout(scene, markers)),
      camera_(canvas_camera(scene, camera, layout_)),
      use_flat_field_(camera.flat_field) {
  const StudioMeshes props = add_studio_props(renderer_, scene);
  const cv::Mat blank(2, 2, CV_8UC3, cv::Scalar::all(255));
  dressing_ = dress_canvas(renderer_, scene, layout_, blank, props.last_id + 1);
}

RenderResult CanvasCamera::photograph(const cv::Mat& canvas_bgr) {
  show_canvas(renderer_, dressing_, canvas_bgr);
  return renderer_.render(camera_);
}

CanvasCamera::View CanvasCamera::sense(const cv::Mat& canvas_bgr, double px_per_mm,
                                       const perception::RectifyCanvasOptions& rectify) {
  perception::CanvasLocateOptions locate;
  locate.layout = layout_;
  perception::RectifyCanvasOptions r = rectify;
  r.px_per_mm = px_per_mm;
  if (use_flat_field_ && r.photometric && !r.flat_field) {
    if (!flat_ || flat_px_per_mm_ != px_per_mm) {
      // The studio's blank (paper white) canvas, as a studio photographs it before painting.
      const cv::Mat blank(canvas_bgr.size(), CV_8UC3, cv::Scalar::all(255));
      const RenderResult photo = photograph(blank);
      const auto where = perception::locate_canvas(photo.bgr, locate, camera_model(camera_));
      flat_ = perception::flat_field_from_blank(photo.bgr, where, layout_, r);
      flat_px_per_mm_ = px_per_mm;
    }
    r.flat_field = flat_;
  }
  View v;
  v.photo = photograph(canvas_bgr);
  v.location = perception::locate_canvas(v.photo.bgr, locate, camera_model(camera_));
  v.rectified = perception::rectify_canvas(v.photo.bgr, v.location, layout_, r);
  return v;
}

CanvasLocalisationError canvas_localisation_error(const Scene& scene, const Camera& camera,
                                                  const perception::CanvasLocation& loc) {
  if (!loc.pose)
    throw std::invalid_argument(
        "canvas localisation error: the location has no pose (no intrinsics)");
  const TrueCanvasPose truth = true_canvas_pose(scene, camera);
  const auto& k = camera.intrinsics;
  CanvasLocalisationError e;
  for (int c = 0; c < 4; ++c) {
    const Eigen::Vector3d corner(c == 1 || c == 2 ? scene.canvas.width_mm : 0.0,
                                 c >= 2 ? scene.canvas.height_mm : 0.0, 0.0);
    const Eigen::Vector3d in_camera = truth.R_camera_canvas * corner + truth.t_camera_canvas_mm;
    const cv::Vec3d px =
        loc.image_to_canvas * cv::Vec3d(k.fx * in_camera.x() / in_camera.z() + k.cx,
                                        k.fy * in_camera.y() / in_camera.z() + k.cy, 1.0);
    e.corner_mm =
        std::max(e.corner_mm, std::hypot(px[0] / px[2] - corner.x(), px[1] / px[2] - corner.y()));
    const cv::Vec3d est = loc.pose->R_camera_canvas * cv::Vec3d(corner.x(), corner.y(), 0.0) +
                          loc.pose->t_camera_canvas_mm;
    e.corner_3d_mm =
        std::max(e.corner_3d_mm, (Eigen::Vector3d(est[0], est[1], est[2]) - in_camera).norm());
  }
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r(i, j) = loc.pose->R_camera_canvas(i, j);
  e.angle_deg = Eigen::AngleAxisd(truth.R_camera_canvas.transpose() * r).angle() * 180.0 / M_PI;
  return e;
}

}  // namespace easel::sim
