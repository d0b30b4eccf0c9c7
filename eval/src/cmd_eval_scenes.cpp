// `easel eval scenes`: the perception stages of a real job (rectify → disparity → background →
// trimap → segment, default parameters unless --params) on every rendered object scene, scored
// against the renderer's id-buffer truth: the rough mask of 3D background subtraction and the
// CIFS mask. The acceptance bound is CIFS IoU ≥ --min-iou on every object. --no-background leaves
// the empty-scene pair out, so the rough mask comes from depth alone.

#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "easel/perception/canvas_markers.hpp"
#include "easel/pipeline/job.hpp"
#include "easel/pipeline/job_directory.hpp"
#include "easel/pipeline/params.hpp"
#include "scene_inputs.hpp"

namespace easel::cli {
namespace {

struct ScenesEvalArgs {
  std::vector<std::string> objects;
  std::uint32_t seed = sim::ObjectSceneOptions{}.seed;
  int supersample = sim::ObjectSceneOptions{}.supersample;
  double noise_sigma = sim::ObjectSceneOptions{}.noise_sigma;
  double min_iou = 0.95;
  bool no_background = false;
  std::string params, json, keep;
};

// The stages a job runs before colour reduction: what the masks depend on.
pipeline::StageList perception_stages() {
  pipeline::StageList all = pipeline::default_stages();
  pipeline::StageList kept;
  for (auto& s : all) {
    const std::string name = s->name();
    kept.push_back(std::move(s));
    if (name == "segment") break;
  }
  return kept;
}

double iou_or_nan(const pipeline::JobDirectory& dir, const std::string& name, const cv::Mat& gt) {
  if (!dir.has(name)) return std::numeric_limits<double>::quiet_NaN();
  return perception::mask_iou(dir.read_image(name) > 127, gt > 127);
}

std::string fixed(double v, int digits) {
  if (std::isnan(v)) return "—";
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

int run(const ScenesEvalArgs& a) {
  std::vector<sim::SceneObject> objects;
  try {
    if (a.objects.empty()) objects = sim::all_scene_objects();
    for (const auto& name : a.objects)
      objects.push_back(sim::parse_scene_object(name));
  } catch (const std::invalid_argument& e) {
    std::cerr << "easel eval scenes: --objects: " << e.what() << "\n";
    return 2;
  }
  nlohmann::json params = nlohmann::json::object();
  try {
    if (!a.params.empty()) params = pipeline::load_params_file(a.params);
  } catch (const std::exception& e) {
    std::cerr << "easel eval scenes: --params: " << e.what() << "\n";
    return 2;
  }
  std::optional<sim::Renderer> renderer;
  try {
    renderer.emplace();
  } catch (const sim::RendererUnavailable& e) {
    std::cerr << "easel eval scenes: " << renderer_unavailable_message(e.what()) << "\n";
    return 3;
  }
  TemporaryFolder scratch("easel-eval-scenes");
  nlohmann::json rows = nlohmann::json::array();
  bool all_pass = true;
  std::cout << "| object | object px | rough IoU | CIFS IoU | ≥ " << fixed(a.min_iou, 2)
            << " | ms |\n|---|---:|---:|---:|:---:|---:|\n";
  for (const auto object : objects) {
    const std::string name = sim::scene_object_name(object);
    sim::ObjectSceneOptions o;
    o.object = object;
    o.seed = a.seed;
    o.supersample = a.supersample;
    o.noise_sigma = a.noise_sigma;
    const auto scene_dir = scratch.path() / name;
    RenderedScene rendered;
    try {
      rendered = render_scene_inputs(*renderer, o, scene_dir / "scene");
    } catch (const std::exception& e) {
      std::cerr << "easel eval scenes: " << name << ": " << e.what() << "\n";
      return 2;
    }
    rendered.inputs.params = params;
    if (a.no_background) {
      rendered.inputs.background_left.reset();
      rendered.inputs.background_right.reset();
    }
    const std::filesystem::path job =
        a.keep.empty() ? scene_dir / "job" : std::filesystem::path(a.keep) / name;
    auto stages = perception_stages();
    pipeline::Observer quiet;
    pipeline::RunOptions run_options;
    run_options.force = true;
    run_options.resume = false;
    const auto start = std::chrono::steady_clock::now();
    const auto result = pipeline::run_job(rendered.inputs, stages, job, quiet, run_options);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    const pipeline::JobDirectory dir(job);
    if (!a.keep.empty()) pipeline::JobDirectory(job).write_image("mask_gt.png", rendered.mask_gt);
    const double rough = iou_or_nan(dir, "rough_mask.png", rendered.mask_gt);
    const double cifs = iou_or_nan(dir, "mask.png", rendered.mask_gt);
    const bool pass = result.succeeded() && cifs >= a.min_iou;
    all_pass = all_pass && pass;
    std::cout << "| " << name << " | " << cv::countNonZero(rendered.mask_gt) << " | "
              << fixed(rough, 4) << " | " << fixed(cifs, 4) << " | " << (pass ? "yes" : "**no**")
              << " | " << fixed(ms, 0) << " |\n";
    if (!result.succeeded())
      std::cerr << "easel eval scenes: " << name << ": " << result.error << "\n";
    rows.push_back({{"object", name},
                    {"object_pixels", cv::countNonZero(rendered.mask_gt)},
                    {"rough_iou", std::isnan(rough) ? nlohmann::json() : nlohmann::json(rough)},
                    {"cifs_iou", std::isnan(cifs) ? nlohmann::json() : nlohmann::json(cifs)},
                    {"pass", pass},
                    {"ms", ms}});
  }
  std::cout << "\nseed " << a.seed << ", supersample " << a.supersample << ", noise σ "
            << a.noise_sigma << "; stages rectify → disparity → background"
            << (a.no_background ? " (depth only, no empty scene)" : "") << " → trimap → segment"
            << (a.params.empty() ? " with default parameters" : " with " + a.params) << "\n";
  if (!a.json.empty()) {
    pipeline::write_file_atomic(
        a.json, nlohmann::json{{"seed", a.seed},
                               {"min_iou", a.min_iou},
                               {"background", a.no_background ? "depth-only" : "empty-scene"},
                               {"objects", rows}}
                    .dump(2));
  }
  return all_pass ? 0 : 1;
}

}  // namespace

void register_eval_scenes(CLI::App& eval, int& exit_code) {
  auto args = std::make_shared<ScenesEvalArgs>();
  CLI::App* cmd = eval.add_subcommand(
      "scenes",
      "Perception stages on the rendered object scenes against the id-buffer truth (needs GL)");
  cmd->add_option("--objects", args->objects, "Objects to render (default: all)")->delimiter(',');
  cmd->add_option("--seed", args->seed, "Texture and sensor-noise seed")->capture_default_str();
  cmd->add_option("--supersample", args->supersample, "Samples per pixel along each axis")
      ->capture_default_str();
  cmd->add_option("--noise", args->noise_sigma, "Sensor noise σ, grey levels")
      ->capture_default_str();
  cmd->add_option("--min-iou", args->min_iou, "The bound on every object's CIFS IoU")
      ->capture_default_str();
  cmd->add_flag("--no-background", args->no_background,
                "Leave the empty-scene pair out: the rough mask comes from depth alone");
  cmd->add_option("--params", args->params, "Stage parameters (JSON) instead of the defaults");
  cmd->add_option("--json", args->json, "Also write the figures as JSON to this file");
  cmd->add_option("--keep", args->keep, "Keep each object's job directory under this folder");
  cmd->callback([args, &exit_code] { exit_code = run(*args); });
}

}  // namespace easel::cli
