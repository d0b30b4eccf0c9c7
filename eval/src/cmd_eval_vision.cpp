// `easel eval vision`: the studio's cameras against the simulator's truth. (1) Canvas localisation
// by the ArUco markers over distances, tilts and photo conditions (clean; noisy and colour-cast),
// with the residual map (missing paint) of the rectified photo against the truth's, the
// photometric correction's peer being the same photo rectified without it. (2) The brush tip from
// the stereo head over arm poses and head elevations, against the paper's plain method (no end-face
// rim correction) in the same run.

#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.hpp"
#include "easel/perception/brush_tip.hpp"
#include "easel/perception/canvas_markers.hpp"
#include "easel/perception/colour_space.hpp"
#include "easel/pipeline/resources.hpp"
#include "easel/sim/brush_view.hpp"
#include "easel/sim/canvas_camera.hpp"
#include "easel/sim/studio_render.hpp"

namespace easel::cli {
namespace {

using Clock = std::chrono::steady_clock;

struct VisionEvalArgs {
  std::string scene, json;
  int width = 640, height = 480;
  double noise = 5.0;
};

// A target and a canvas that painted it except for paper patches (2 px/mm), scaled to the canvas.
std::pair<cv::Mat, cv::Mat> target_and_canvas(const sim::Scene& scene) {
  const cv::Size size(static_cast<int>(scene.canvas.width_mm * 2),
                      static_cast<int>(scene.canvas.height_mm * 2));
  const auto at = [&](double fx, double fy) {
    return cv::Point(static_cast<int>(fx * size.width), static_cast<int>(fy * size.height));
  };
  const auto box = [&](double x, double y, double w, double h) {
    return cv::Rect(at(x, y), at(x + w, y + h));
  };
  cv::Mat target(size, CV_8UC3, cv::Scalar(230, 240, 245));
  cv::rectangle(target, box(0.07, 0.07, 0.38, 0.37), cv::Scalar(40, 60, 190), -1);
  cv::circle(target, at(0.7, 0.55), static_cast<int>(0.25 * size.height), cv::Scalar(170, 110, 30),
             -1);
  cv::rectangle(target, box(0.12, 0.63, 0.63, 0.2), cv::Scalar(40, 150, 70), -1);
  cv::Mat canvas = target.clone();
  for (const cv::Rect& r :
       {box(0.11, 0.1, 0.1, 0.12), box(0.31, 0.25, 0.05, 0.1), box(0.62, 0.47, 0.11, 0.08),
        box(0.77, 0.63, 0.08, 0.1), box(0.19, 0.67, 0.15, 0.07), box(0.87, 0.1, 0.06, 0.2)})
    canvas(r).setTo(cv::Scalar::all(255));
  return {target, canvas};
}

cv::Mat cast_and_noise(const cv::Mat& bgr, double sigma) {
  cv::Mat f;
  bgr.convertTo(f, CV_32FC3);
  cv::multiply(f, cv::Scalar(0.75, 0.9, 1.05), f);
  cv::add(f, cv::Scalar(10, 0, -8), f);
  cv::Mat noise(f.size(), CV_32FC3);
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(sigma));
  f += noise;
  cv::Mat out;
  f.convertTo(out, CV_8UC3);
  return out;
}

int run_eval_vision(const VisionEvalArgs& args) {
  const std::filesystem::path scene_file = args.scene.empty()
                                               ? pipeline::find_resource("assets/studio/scene.json")
                                               : std::filesystem::path(args.scene);
  const sim::Scene scene = sim::load_scene(scene_file);
  const sim::RendererProbe probe = sim::probe_renderer();
  if (!probe.available) {
    std::cerr << "easel eval vision: no renderer: " << probe.reason << "\n";
    return 2;
  }
  std::cout << "renderer: " << probe.gl_renderer << "\n\n";
  nlohmann::json out = {{"canvas", nlohmann::json::array()}, {"brush", nlohmann::json::array()}};
  const auto [target, canvas] = target_and_canvas(scene);
  const cv::Mat truth_missing = perception::missing_paint_mask(target, canvas);
  cv::setRNGSeed(20261214);

  std::cout
      << "## Canvas localisation (" << args.width << "x" << args.height
      << "), ArUco markers vs the simulator's canvas pose\n\n"
      << "| distance m | tilt deg | photo | corner mm (homography) | corner mm (pose) | angle deg "
         "| residual IoU | IoU without photometry | locate+rectify ms |\n"
      << "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  double worst_corner = 0, worst_angle = 0, worst_iou = 1;
  for (const double distance : {0.7, 0.9, 1.2}) {
    for (const double tilt : {0.0, 20.0, 35.0, 45.0, 55.0}) {
      sim::CanvasCamera cam(scene, {args.width, args.height, distance, tilt, 0.9});
      const cv::Mat clean = cam.photograph(canvas).bgr;
      for (const bool noisy : {false, true}) {
        const cv::Mat photo = noisy ? cast_and_noise(clean, args.noise) : clean;
        const std::string condition =
            noisy ? "noise σ " + std::to_string(static_cast<int>(args.noise)) + " + cast" : "clean";
        nlohmann::json row = {{"distance_m", distance}, {"tilt_deg", tilt}, {"photo", condition}};
        std::cout << "| " << distance << " | " << tilt << " | " << condition << " | ";
        try {
          const auto t0 = Clock::now();
          perception::CanvasLocateOptions locate;
          locate.layout = cam.layout();
          const auto loc =
              perception::locate_canvas(photo, locate, sim::camera_model(cam.camera()));
          const cv::Mat rectified =
              perception::rectify_canvas(photo, loc, cam.layout(), {2.0, true});
          const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
          const cv::Mat raw = perception::rectify_canvas(photo, loc, cam.layout(), {2.0, false});
          const sim::CanvasLocalisationError e =
              sim::canvas_localisation_error(scene, cam.camera(), loc);
          const double i = perception::mask_iou(perception::missing_paint_mask(target, rectified),
                                                truth_missing);
          const double i_raw =
              perception::mask_iou(perception::missing_paint_mask(target, raw), truth_missing);
          worst_corner = std::max({worst_corner, e.corner_mm, e.corner_3d_mm});
          worst_angle = std::max(worst_angle, e.angle_deg);
          worst_iou = std::min(worst_iou, i);
          std::cout << std::fixed << std::setprecision(3) << e.corner_mm << " | " << e.corner_3d_mm
                    << " | " << e.angle_deg << " | " << i << " | " << i_raw << " | "
                    << std::setprecision(1) << ms << " |\n"
                    << std::defaultfloat << std::setprecision(6);
          row.update({{"corner_mm", e.corner_mm},
                      {"corner_3d_mm", e.corner_3d_mm},
                      {"angle_deg", e.angle_deg},
                      {"residual_iou", i},
                      {"residual_iou_without_photometry", i_raw},
                      {"ms", ms}});
        } catch (const perception::CanvasNotFound& e) {
          std::cout << e.what() << " | | | | | |\n";
          row["error"] = e.what();
        }
        out["canvas"].push_back(row);
      }
    }
  }
  std::cout << "\nworst over the located views: corner " << worst_corner << " mm, angle "
            << worst_angle << " deg, residual IoU " << worst_iou << "\n\n";

  const sim::Arm arm = sim::load_arm(scene);
  sim::Renderer renderer;
  const sim::StudioMeshes studio = sim::add_studio(renderer, scene, arm, arm.home);
  const auto n = arm.home.size();
  const auto unit = [&](int j, double v) -> Eigen::VectorXd {
    return v * Eigen::VectorXd::Unit(n, j);
  };
  const std::vector<std::pair<std::string, Eigen::VectorXd>> poses{
      {"home", arm.home},
      {"wrist -0.35", arm.home - unit(4, 0.35)},
      {"wrist +0.3", arm.home + unit(4, 0.3)},
      {"base +0.4, wrist +0.25", arm.home + unit(0, 0.4) + unit(4, 0.25)},
      {"roll +0.35", arm.home + unit(3, 0.35)},
      {"roll -0.3, base -0.3", arm.home + unit(3, -0.3) + unit(0, -0.3)},
      {"shoulder +0.2, elbow -0.3", arm.home + unit(1, 0.2) - unit(2, 0.3)}};
  std::cout
      << "## Brush tip from the stereo head (" << arm.home.size()
      << "-DOF arm, 640x480 pair, baseline 60 mm, 0.35 m), vs the true tool frame\n\n"
      << "| pose | elevation deg | tip error mm | paper's plain method mm | axis error deg |\n"
      << "| --- | --- | --- | --- | --- |\n";
  double worst_tip = 0, worst_plain = 0;
  for (const auto& [name, q] : poses) {
    sim::pose_arm(renderer, studio, arm, q);
    for (const double elevation : {0.0, 10.0, 25.0, 40.0}) {
      sim::BrushViewOptions view;
      view.elevation_deg = elevation;
      const sim::StereoHead head = sim::head_facing_brush(arm, q, view);
      const sim::StereoFrames f = sim::render_stereo(renderer, head);
      const Eigen::Vector3d truth = sim::tip_in_camera(arm, q, head.left());
      nlohmann::json row = {{"pose", name}, {"elevation_deg", elevation}};
      std::cout << "| " << name << " | " << elevation << " | ";
      try {
        perception::BrushTipOptions plain;
        plain.handle_radius_mm = 0.0;
        const auto tip =
            perception::locate_brush_tip(f.left.bgr, f.right.bgr, head.calibration(), {});
        const auto tip0 =
            perception::locate_brush_tip(f.left.bgr, f.right.bgr, head.calibration(), plain);
        const double e =
            (Eigen::Vector3d(tip.tip[0], tip.tip[1], tip.tip[2]) - truth).norm() * 1000;
        const double e0 =
            (Eigen::Vector3d(tip0.tip[0], tip0.tip[1], tip0.tip[2]) - truth).norm() * 1000;
        const Eigen::Vector3d axis =
            head.left().pose.linear().transpose() * arm.tool_pose(q).linear().col(2);
        const double a =
            std::acos(std::clamp(axis.dot(Eigen::Vector3d(tip.axis[0], tip.axis[1], tip.axis[2])),
                                 -1.0, 1.0)) *
            180.0 / M_PI;
        worst_tip = std::max(worst_tip, e);
        worst_plain = std::max(worst_plain, e0);
        std::cout << std::fixed << std::setprecision(2) << e << " | " << e0 << " | " << a << " |\n"
                  << std::defaultfloat << std::setprecision(6);
        row.update({{"tip_error_mm", e}, {"plain_error_mm", e0}, {"axis_error_deg", a}});
      } catch (const perception::BrushNotFound& e) {
        std::cout << e.what() << " | | |\n";
        row["error"] = e.what();
      }
      out["brush"].push_back(row);
    }
  }
  std::cout << "\nworst tip error " << worst_tip << " mm (paper's plain method " << worst_plain
            << " mm)\n";
  out["summary"] = {{"worst_corner_mm", worst_corner},
                    {"worst_angle_deg", worst_angle},
                    {"worst_residual_iou", worst_iou},
                    {"worst_tip_mm", worst_tip},
                    {"worst_plain_tip_mm", worst_plain}};
  if (!args.json.empty()) std::ofstream(args.json) << out.dump(2) << "\n";
  return 0;
}

}  // namespace

void register_eval_vision(CLI::App& eval, int& exit_code) {
  auto args = std::make_shared<VisionEvalArgs>();
  CLI::App* cmd = eval.add_subcommand(
      "vision", "Canvas localisation by ArUco markers and the brush tip vs the simulator's truth");
  cmd->add_option("--scene", args->scene, "Studio scene.json (default: the bundled studio)");
  cmd->add_option("--json", args->json, "Write every row here");
  cmd->add_option("--width", args->width, "Canvas camera image width")->check(CLI::Range(64, 8192));
  cmd->add_option("--height", args->height, "Canvas camera image height")
      ->check(CLI::Range(48, 8192));
  cmd->add_option("--noise", args->noise, "Gaussian noise sigma of the noisy photos (8-bit levels)")
      ->check(CLI::Range(0.0, 50.0));
  cmd->callback([args, &exit_code]() {
    try {
      exit_code = run_eval_vision(*args);
    } catch (const std::exception& e) {
      std::cerr << "easel eval vision: " << e.what() << "\n";
      exit_code = 2;
    }
  });
}

}  // namespace easel::cli
