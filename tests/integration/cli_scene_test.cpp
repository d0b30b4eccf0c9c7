// `easel run --scene`, `easel eval scenes` and how both behave on a machine without GL (made so
// genuinely: EASEL_EGL_LIBRARY names a library that does not exist).

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli_support.hpp"
#include "easel/perception/canvas_markers.hpp"
#include "easel/pipeline/job_directory.hpp"
#include "easel/sim/renderer.hpp"
#include "easel/testing/test_support.hpp"

namespace {

using easel::testing::cli::Outcome;
using easel::testing::cli::run_cli;
using easel::testing::cli::run_shell;

constexpr const char* kNoGl = "EASEL_EGL_LIBRARY=/nonexistent/libEGL-not-here.so.1 ";

#define EASEL_REQUIRE_RENDERER()                                               \
  static const easel::sim::RendererProbe probe = easel::sim::probe_renderer(); \
  if (!probe.available) GTEST_SKIP() << "no renderer here: " << probe.reason

Outcome run_cli_without_gl(const std::string& args) {
  // The variable goes in front of the whole command line.
  return run_shell(std::string(kNoGl) + easel::testing::cli::cli_path() + " " + args);
}

// The rendered-input bound (docs/scenes.md): CIFS IoU >= 0.95 against the id-buffer truth on at
// least five of the six objects, and no object's rough mask far off.
TEST(CliScene, EvalScenesMeetsTheBoundOnAtLeastFiveOfTheSixObjects) {
  EASEL_REQUIRE_RENDERER();
  const easel::testing::ScratchDir tmp;
  const auto json = tmp / "scenes.json";
  const Outcome o = run_cli("eval scenes --min-iou 0.9 --json " + json.string());
  EXPECT_EQ(o.exit_code, 0) << o.output;
  std::ifstream in(json);
  const auto figures = nlohmann::json::parse(in);
  ASSERT_EQ(figures["objects"].size(), 6U) << o.output;
  int at_bound = 0;
  for (const auto& row : figures["objects"]) {
    if (row["cifs_iou"].get<double>() >= 0.95) ++at_bound;
    EXPECT_GE(row["rough_iou"].get<double>(), 0.9) << row.dump();
  }
  EXPECT_GE(at_bound, 5) << o.output;
}

// The depth-only bound (#24, docs/perception-stereo.md): without the empty-scene pair, CIFS IoU >=
// 0.90 on at least five of the six objects, every rough mask from depth alone.
TEST(CliScene, EvalScenesWithoutTheEmptySceneMeetsTheDepthOnlyBound) {
  EASEL_REQUIRE_RENDERER();
  const easel::testing::ScratchDir tmp;
  const auto json = tmp / "scenes.json";
  const Outcome o = run_cli("eval scenes --no-background --min-iou 0.9 --seed 1 --keep " +
                            (tmp / "jobs").string() + " --json " + json.string());
  std::ifstream in(json);
  const auto figures = nlohmann::json::parse(in);
  EXPECT_EQ(figures["background"], "depth-only");
  ASSERT_EQ(figures["objects"].size(), 6U) << o.output;
  int at_bound = 0;
  for (const auto& row : figures["objects"]) {
    if (row["cifs_iou"].get<double>() >= 0.9) ++at_bound;
    const easel::pipeline::JobDirectory job(tmp / "jobs" / row["object"].get<std::string>());
    const auto manifest = job.read_json("manifest.json");
    EXPECT_FALSE(job.has("background_view.png")) << "the empty scene was left out";
    EXPECT_EQ(manifest["stages"][3]["metrics"]["method"], "depth-only") << row.dump();
  }
  EXPECT_GE(at_bound, 5) << o.output;
}

TEST(CliScene, RunSceneRendersTheJobsInputsAndScoresTheMaskAgainstTheTruth) {
  EASEL_REQUIRE_RENDERER();
  const easel::testing::ScratchDir tmp;
  const auto out = tmp / "job";
  // Colour reduction to planning on the paint model with coarse brushes: the perception result is
  // what is checked here, the painting is the other tests' business.
  const auto params = tmp / "params.json";
  std::ofstream(params) << R"({"plan": {"radii_mm": [12]}, "paint": {"rounds": 0}})";
  const Outcome o =
      run_cli("run --scene ball --params " + params.string() + " --out " + out.string());
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const easel::pipeline::JobDirectory dir(out);
  EXPECT_EQ(dir.read_json("manifest.json")["state"], "succeeded");
  ASSERT_TRUE(dir.has("mask_gt.png"));
  ASSERT_TRUE(dir.has("mask.png"));
  ASSERT_TRUE(dir.has("canvas.png"));
  const double iou = easel::perception::mask_iou(dir.read_image("mask.png") > 127,
                                                 dir.read_image("mask_gt.png") > 127);
  EXPECT_GE(iou, 0.95);
  EXPECT_NE(o.output.find("mask IoU against the rendered ground truth"), std::string::npos)
      << o.output;
}

TEST(CliScene, UnknownSceneNamesTheKnownOnes) {
  const easel::testing::ScratchDir tmp;
  const Outcome o = run_cli("run --scene teapot --out " + (tmp / "job").string());
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find("teapot"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("vase"), std::string::npos) << o.output;
  EXPECT_FALSE(std::filesystem::exists(tmp / "job"));
}

TEST(CliScene, WithoutGlRunSceneSaysWhatIsMissingAndWhatWorksInstead) {
  const easel::testing::ScratchDir tmp;
  const Outcome o =
      run_cli_without_gl("run --scene sample --arm sim --out " + (tmp / "job").string());
  EXPECT_EQ(o.exit_code, 3) << o.output;
  EXPECT_NE(o.output.find("libEGL-not-here.so.1"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("libegl1"), std::string::npos) << "names the package: " << o.output;
  EXPECT_NE(o.output.find("--sample vase"), std::string::npos) << o.output;
  EXPECT_FALSE(std::filesystem::exists(tmp / "job")) << "nothing may be started";
  const Outcome eval = run_cli_without_gl("eval scenes --objects vase");
  EXPECT_EQ(eval.exit_code, 3) << eval.output;
  EXPECT_NE(eval.output.find("--sample vase"), std::string::npos) << eval.output;
}

TEST(CliScene, WithoutGlTheSampleStillPaintsOnTheSimulatedArm) {
  const easel::testing::ScratchDir tmp;
  const auto out = tmp / "job";
  // Few, coarse strokes and one feedback round: the round senses the canvas, which without a
  // renderer falls back to the simulator's own canvas and says so.
  const auto params = tmp / "params.json";
  std::ofstream(params)
      << R"({"plan": {"radii_mm": [14]}, "paint": {"rounds": 1, "feedback_radii_mm": [10]}})";
  const Outcome o = run_cli_without_gl("run --sample vase --arm sim --params " + params.string() +
                                       " --out " + out.string());
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("simulator's canvas"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("libEGL-not-here.so.1"), std::string::npos) << o.output;
  const easel::pipeline::JobDirectory dir(out);
  EXPECT_EQ(dir.read_json("manifest.json")["state"], "succeeded");
  EXPECT_EQ(dir.read_json("manifest.json")["arm"], "sim");
  const cv::Mat canvas = dir.read_image("canvas.png");
  ASSERT_FALSE(canvas.empty());
  cv::Mat grey;
  cv::cvtColor(canvas, grey, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(grey < 200), static_cast<int>(grey.total() / 20)) << "paint landed";
}

}  // namespace
