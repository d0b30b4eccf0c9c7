// `easel run`: one job from a stereo pair to a painting, written to a job directory. The pair is
// the user's images, a bundled sample (--sample) or an object scene the simulator renders
// in-process (--scene), whose ground-truth mask is then kept with the job and scored.

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <stop_token>
#include <thread>

#include "commands.hpp"
#include "easel/perception/canvas_markers.hpp"
#include "easel/pipeline/arm.hpp"
#include "easel/pipeline/errors.hpp"
#include "easel/pipeline/job.hpp"
#include "easel/pipeline/job_directory.hpp"
#include "progress_printer.hpp"
#include "scene_inputs.hpp"

namespace easel::cli {
namespace {

struct RunArgs {
  std::string left, right, background_left, background_right, calibration, params, out;
  std::string sample, scene;
  std::string box, scribbles, trimap, mask;
  std::string from, from_stage;
  std::uint32_t seed = sim::ObjectSceneOptions{}.seed;
  std::string arm = "model";
  bool force = false;
  bool no_resume = false;
  bool timings = false;
};

std::atomic<bool> g_interrupted{false};
extern "C" void on_interrupt(int /*sig*/) {
  g_interrupted.store(true);
}

// Ctrl+C cancels the job through its one token: a signal handler may only set an atomic, so a
// thread hands it on (JobControl locks and notifies, which a handler must not).
class InterruptToCancel {
 public:
  explicit InterruptToCancel(pipeline::JobControl& control)
      : watcher_([&control](const std::stop_token& stop) {
          while (!stop.stop_requested()) {
            if (g_interrupted.load()) {
              control.request_cancel();
              return;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
          }
        }) {
    (void)std::signal(SIGINT, on_interrupt);
  }

 private:
  std::jthread watcher_;
};

pipeline::JobInputs inputs_from_files(const RunArgs& a) {
  if (a.left.empty() || a.right.empty()) {
    throw std::invalid_argument(std::string(a.left.empty() ? "no images" : "no right image") +
                                ": give LEFT and RIGHT images, --sample NAME or --scene NAME");
  }
  pipeline::JobInputs in;
  in.left = a.left;
  in.right = a.right;
  if (!a.background_left.empty()) {
    in.background_left = a.background_left;
  }
  if (!a.background_right.empty()) {
    in.background_right = a.background_right;
  }
  if (!a.calibration.empty()) {
    in.calibration = a.calibration;
  }
  return in;
}

// --from JOB: the parent's images, parameters and guidance; new guidance replaces all of its.
pipeline::JobInputs rerun_inputs(const RunArgs& a) {
  if (!a.left.empty() || !a.background_left.empty() || !a.calibration.empty()) {
    throw std::invalid_argument(
        "--from: a rerun takes the images and calibration of the job it reruns; give no LEFT, "
        "RIGHT, --background-* or --calibration");
  }
  pipeline::JobInputs in = pipeline::inputs_of_job(a.from);
  if (!a.box.empty() || !a.scribbles.empty() || !a.trimap.empty() || !a.mask.empty()) {
    in.guidance = {};
  }
  return in;
}

void add_guidance(const RunArgs& a, pipeline::GuidanceInputs& g) {
  if (!a.box.empty()) {
    g.box = a.box;
  }
  if (!a.scribbles.empty()) {
    g.scribbles = a.scribbles;
  }
  if (!a.trimap.empty()) {
    g.trimap = a.trimap;
  }
  if (!a.mask.empty()) {
    g.mask = a.mask;
  }
}

// The job's mask against the rendered truth, kept next to it as mask_gt.png.
void score_against_truth(const std::string& out, const cv::Mat& mask_gt) {
  pipeline::JobDirectory dir(out);
  dir.write_image("mask_gt.png", mask_gt);
  if (!dir.has("mask.png")) {
    std::cerr << "easel: no mask.png in the job, so no IoU against mask_gt.png\n";
    return;
  }
  const cv::Mat mask = dir.read_image("mask.png");
  std::cout << "mask IoU against the rendered ground truth (mask_gt.png): " << std::fixed
            << std::setprecision(4) << perception::mask_iou(mask > 127, mask_gt > 127) << "\n";
}

// --timings: each stage's wall time and the time its files took (manifest io_ms), and the job's
// wall time around run_job (inputs read, checked and decoded included). A stage's images are
// encoded and written on threads beside its computing, so its file times may exceed its wall time.
void print_timings(const pipeline::Manifest& manifest, double job_ms) {
  std::printf("%-12s %9s   %s\n", "stage", "wall ms", "files ms: encode + write (beside it), read");
  double to_strokes = 0.0;
  bool past_plan = false;
  for (const auto& stage : manifest.stages) {
    if (!stage.ms) {
      continue;  // skipped, or earlier
    }
    const pipeline::IoSpent io = stage.io_ms.value_or(pipeline::IoSpent{});
    std::printf("%-12s %9.1f   %6.1f + %6.1f, %6.1f\n", stage.name.c_str(), *stage.ms, io.encode_ms,
                io.write_ms, io.read_ms);
    if (!past_plan) {
      to_strokes += *stage.ms;
    }
    past_plan = past_plan || stage.name == "plan";
  }
  std::printf("stereo pair to strokes (ingest ... plan): %.1f ms; the whole job: %.1f ms\n",
              to_strokes, job_ms);
}

// The exit code of a command line that names its images wrongly, or 0.
int refuse_sources(const RunArgs& a) {
  const int sources = (a.left.empty() && a.right.empty() ? 0 : 1) + (a.sample.empty() ? 0 : 1) +
                      (a.scene.empty() ? 0 : 1);
  if (sources > 1) {
    std::cerr << "easel: give one of LEFT RIGHT images, --sample NAME or --scene NAME\n";
    return 2;
  }
  // Checked here, not by CLI11, so that a missing image is named before a missing --out.
  if (sources == 1 && a.sample.empty() && a.scene.empty() && a.right.empty()) {
    std::cerr
        << "easel: no right image: give LEFT and RIGHT images, --sample NAME or --scene NAME\n";
    return 2;
  }
  if (a.out.empty()) {
    std::cerr << "easel: --out DIR is required (the job directory to write)\n";
    return 2;
  }
  return 0;
}

// The job's inputs from the command line (a rendered scene's files live in `scene_files`, its
// truth in `mask_gt`): 0, or the exit code of a refusal already printed.
int job_inputs(const RunArgs& a, pipeline::JobInputs& in,
               std::optional<TemporaryFolder>& scene_files, cv::Mat& mask_gt) {
  if (!a.scene.empty()) {
    sim::ObjectSceneOptions scene;
    try {
      scene.object = scene_from_name(a.scene);
    } catch (const std::invalid_argument& e) {
      std::cerr << "easel: --scene: " << e.what() << "\n";
      return 2;
    }
    scene.seed = a.seed;
    try {
      sim::Renderer renderer;
      scene_files.emplace("easel-scene");
      auto rendered = render_scene_inputs(renderer, scene, scene_files->path());
      in = std::move(rendered.inputs);
      mask_gt = rendered.mask_gt;
    } catch (const sim::RendererUnavailable& e) {
      std::cerr << "easel: " << renderer_unavailable_message(e.what()) << "\n";
      return 3;
    }
  } else if (!a.sample.empty()) {
    in = sample_inputs(a.sample);
  } else if (!a.from.empty()) {
    in = rerun_inputs(a);
  } else {
    in = inputs_from_files(a);
  }
  if (!a.params.empty()) {
    // A rerun's parameters change the parent's (RFC 7386 merge patch); a new job's are these.
    const nlohmann::json given = pipeline::load_params_file(a.params);
    if (a.from.empty()) {
      in.params = given;
    } else {
      in.params.merge_patch(given);
    }
  }
  add_guidance(a, in.guidance);
  return 0;
}

// The run's last lines and exit code.
int report(const pipeline::JobResult& result, const RunArgs& a) {
  if (!result.succeeded()) {
    // The arm may still be moving: said first, apart from the error, so nobody misses it.
    if (!result.alarm.empty()) {
      std::cerr << "easel: ALARM: " << result.alarm << "\n";
    }
    std::cerr << "easel: " << result.error << "\n";
    return 1;
  }
  if (!result.nothing_painted.empty()) {
    std::cerr << "easel: job finished, but NOTHING WAS PAINTED: " << result.nothing_painted
              << "; artifacts and manifest.json in " << a.out << "\n";
    return 0;
  }
  std::cerr << "easel: job finished; artifacts and manifest.json in " << a.out << "\n";
  return 0;
}

int run(const RunArgs& a) {
  if (const int refused = refuse_sources(a); refused != 0) {
    return refused;
  }
  try {
    pipeline::JobInputs in;
    std::optional<TemporaryFolder> scene_files;
    cv::Mat mask_gt;
    if (const int refused = job_inputs(a, in, scene_files, mask_gt); refused != 0) {
      return refused;
    }
    pipeline::RunOptions opts;
    try {
      opts.arm = pipeline::make_arm(a.arm);
    } catch (const std::exception& e) {
      std::cerr << "easel: --arm: " << e.what() << "\n";
      return 2;
    }
    if (!a.from.empty()) {
      opts.parent = a.from;
    }
    if (!a.from_stage.empty()) {
      opts.from_stage = a.from_stage;
    }
    opts.force = a.force;
    opts.resume = !a.no_resume;
    pipeline::JobControl control;
    opts.control = &control;
    const InterruptToCancel interrupt(control);
    auto stages = pipeline::default_stages();
    ProgressPrinter printer(stderr, ::isatty(STDERR_FILENO) != 0);
    const auto t0 = std::chrono::steady_clock::now();
    const auto result = pipeline::run_job(in, stages, a.out, printer, opts);
    const double job_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (a.timings) {
      print_timings(result.manifest, job_ms);
    }
    if (!mask_gt.empty()) {
      score_against_truth(a.out, mask_gt);
    }
    return report(result, a);
  } catch (const std::exception& e) {  // InputError and ParamError name the input themselves
    std::cerr << "easel: " << e.what() << "\n";
  }
  return 2;
}

}  // namespace

void register_run(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "Run a painting job on a stereo pair");
  cmd->add_option("left", args->left, "Left image of the stereo pair");
  cmd->add_option("right", args->right, "Right image of the stereo pair");
  cmd->add_option("--background-left", args->background_left, "Left image of the empty scene");
  cmd->add_option("--background-right", args->background_right, "Right image of the empty scene");
  cmd->add_option("--calibration", args->calibration, "Stereo calibration (OpenCV YAML)");
  cmd->add_option("--sample", args->sample,
                  "A bundled sample scene (assets/samples/NAME, e.g. vase) instead of images");
  cmd->add_option("--scene", args->scene,
                  "Render an object scene in-process instead of images (needs OpenGL/EGL): " +
                      scene_names_help());
  cmd->add_option("--seed", args->seed, "--scene: texture and sensor-noise seed")
      ->capture_default_str();
  cmd->add_option("--params", args->params, "Parameters: JSON object of stage sections");
  cmd->add_option("--from", args->from,
                  "Rerun the job in this directory with other guidance or --params: its finished "
                  "stages before the first the change affects are reused (into --out)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--from-stage", args->from_stage,
                  "With --from: run this stage and those after it again even if nothing they "
                  "read changed");
  cmd->add_option("--box", args->box,
                  "Guidance: the object lies inside x,y,width,height (pixels of LEFT)");
  cmd->add_option("--scribbles", args->scribbles,
                  "Guidance: a picture of LEFT's size, dark = background, light = foreground, "
                  "mid grey = unmarked");
  cmd->add_option("--trimap", args->trimap,
                  "Guidance: a trimap of LEFT's size (0 / 128 / 255, or alphamat-style) to "
                  "segment on instead of the automatic one");
  cmd->add_option("--mask", args->mask,
                  "Guidance: the object's mask (> 127 foreground) instead of the background "
                  "stage's rough mask");
  cmd->add_option("--out", args->out, "Job directory to write (created; required)");
  cmd->add_option("--arm", args->arm, "What paints the plan: " + pipeline::arm_spec_help())
      ->capture_default_str();
  cmd->add_flag("--force", args->force, "Replace the job directory when it is not resumed");
  cmd->add_flag("--timings", args->timings,
                "Print each stage's wall time and the time its files took (encoding, writing, "
                "reading)");
  cmd->add_flag("--no-resume", args->no_resume,
                "Start from the first stage even if the job directory holds this job");
  cmd->callback([args, &exit_code] { exit_code = run(*args); });
}

}  // namespace easel::cli
