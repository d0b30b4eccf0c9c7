// `easel run --arm` as a user runs it: the bundled sample painted by the simulated studio (the
// 6-axis arm, foreign arms with the default brush, the 3-axis gantry).

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "easel/perception/colour_space.hpp"
#include "easel/pipeline/job_directory.hpp"
#include "easel/planning/palette.hpp"
#include "easel/testing/test_support.hpp"

namespace {

using easel::testing::cli::full_sample_args;
using easel::testing::cli::Outcome;
using easel::testing::cli::run_cli;
using easel::testing::cli::sample;

double mean_delta_e_inside(const cv::Mat& bgr, const cv::Mat& target_lab, const cv::Mat& mask) {
  const cv::Mat lab = easel::perception::bgr_to_lab(bgr);
  double sum = 0.0;
  int n = 0;
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      if (mask.at<unsigned char>(y, x) == 0) continue;
      sum += cv::norm(lab.at<cv::Vec3f>(y, x) - target_lab.at<cv::Vec3f>(y, x));
      ++n;
    }
  }
  return n > 0 ? sum / n : 0.0;
}

const nlohmann::json& stage(const nlohmann::json& manifest, const std::string& name) {
  for (const auto& s : manifest["stages"]) {
    if (s["name"] == name) return s;
  }
  throw std::runtime_error("no stage " + name);
}

// The JSON chunk of a glTF binary (recording.glb).
nlohmann::json glb_json(const std::filesystem::path& glb_path) {
  std::string glb(std::filesystem::file_size(glb_path), '\0');
  std::ifstream(glb_path, std::ios::binary)
      .read(glb.data(), static_cast<std::streamsize>(glb.size()));
  EXPECT_GT(glb.size(), 20U);
  EXPECT_EQ(glb.substr(0, 4), "glTF");
  EXPECT_EQ(glb.substr(16, 4), "JSON");
  std::uint32_t json_bytes = 0;
  std::memcpy(&json_bytes, glb.data() + 12, sizeof json_bytes);
  if (glb.size() < 20U + json_bytes) throw std::runtime_error("recording.glb is cut short");
  return nlohmann::json::parse(glb.substr(20, json_bytes));
}

// The Khronos validator accepts the file (when it is installed; it exits 77 when not).
void expect_the_validator_accepts(const std::filesystem::path& glb_path,
                                  const std::filesystem::path& scratch) {
  const auto validator = easel::testing::source_dir() / "tools/gltf-validate/validate.sh";
  const auto report = scratch / "validator.txt";
  const int validated = std::system(
      (validator.string() + " " + glb_path.string() + " >" + report.string() + " 2>&1").c_str());
  if (WIFEXITED(validated) && WEXITSTATUS(validated) != 77) {
    std::string text(std::filesystem::file_size(report), '\0');
    std::ifstream(report).read(text.data(), static_cast<std::streamsize>(text.size()));
    EXPECT_EQ(WEXITSTATUS(validated), 0) << text;
  }
}

// The painting is not blank and is far closer to the target than the bare canvas.
void expect_far_closer_than_bare(const easel::pipeline::JobDirectory& dir) {
  const cv::Mat mask = dir.read_image("mask.png");
  const cv::Mat labels = dir.read_image("labels.png");
  const auto palette = easel::planning::palette_from_json(dir.read_json("palette.json"));
  const cv::Mat target = easel::planning::target_lab(labels, mask, palette, {100.F, 0.F, 0.F});
  const cv::Mat canvas = dir.read_image("canvas.png");
  ASSERT_EQ(canvas.size(), mask.size());
  const double painted = mean_delta_e_inside(canvas, target, mask);
  const double bare =
      mean_delta_e_inside(cv::Mat(mask.size(), CV_8UC3, cv::Scalar::all(255)), target, mask);
  EXPECT_LT(painted, 0.5 * bare) << "painted " << painted << ", bare canvas " << bare;
}

// One motion program: the duration the plan predicts for a controller running UR-like
// trapezoidal profiles is what the simulated machine took, within 5 %.
void expect_the_plan_predicts_the_time(const nlohmann::json& ex) {
  const double predicted = ex["planned_duration_s"].get<double>();
  ASSERT_GT(predicted, 0.0) << ex.dump();
  EXPECT_NEAR(ex["sim_time_s"].get<double>() / predicted, 1.0, 0.05)
      << "simulated " << ex["sim_time_s"] << " s, planned " << predicted << " s";
}

TEST(CliArm, SimulatedStudioPaintsTheSample) {
  easel::testing::ScratchDir tmp;
  const auto out = tmp / "job";
  // The open-loop plan only: ~790 strokes, about 26 simulated minutes. The feedback rounds through
  // the arm are covered by the pipeline's unit tests; the full job is measured in docs/sim.md.
  const auto params = tmp / "params.json";
  std::ofstream(params) << R"({"paint": {"rounds": 0}})";
  const Outcome o = run_cli("run " + full_sample_args() + " --arm sim --params " + params.string() +
                            " --out " + out.string());
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const easel::pipeline::JobDirectory dir(out);
  const auto manifest = dir.read_json("manifest.json");
  EXPECT_EQ(manifest["arm"], "sim");
  const auto& paint = stage(manifest, "paint");
  ASSERT_EQ(paint["status"], "succeeded") << paint.dump();
  const auto& m = paint["metrics"];
  EXPECT_GT(m["strokes_planned"].get<int>(), 50);
  EXPECT_EQ(m["strokes_executed"], m["strokes_planned"]);

  const auto ex = dir.read_json("execution.json");
  EXPECT_EQ(ex["driver"], "sim");
  EXPECT_EQ(ex["strokes_planned"], m["strokes_planned"]);
  EXPECT_EQ(ex["strokes_executed"], m["strokes_executed"]);
  int planned = 0;
  double sim_s = 0.0;
  for (const auto& r : ex["rounds"]) {
    planned += r["strokes_planned"].get<int>();
    sim_s += r["sim_time_s"].get<double>();
  }
  EXPECT_EQ(planned, ex["strokes_planned"].get<int>());
  EXPECT_NEAR(sim_s, ex["sim_time_s"].get<double>(), 1e-6);
  expect_the_plan_predicts_the_time(ex);
  EXPECT_EQ(ex["rounds"][0]["strokes_planned"].get<std::size_t>(),
            dir.read_json("strokes.json")["strokes"].size());
  EXPECT_NEAR(ex["real_time_factor"].get<double>(),
              ex["sim_time_s"].get<double>() / ex["wall_time_s"].get<double>(), 1e-6);

  // The session's 3D replay: a glTF binary whose painted-stroke count is the executed strokes, and
  // which the Khronos validator accepts (when it is installed).
  const auto glb_path = out / "recording.glb";
  ASSERT_TRUE(std::filesystem::exists(glb_path));
  const auto gltf = glb_json(glb_path);
  EXPECT_EQ(gltf["asset"]["extras"]["easel"]["strokes_executed"], m["strokes_executed"]);
  expect_the_validator_accepts(glb_path, tmp.path());
  expect_far_closer_than_bare(dir);
}

// How far a node's animated `path` ("translation", "rotation") ranges in each component over the
// session: max - min of its output accessor (glTF accessors carry both). Empty when not animated.
std::vector<double> animated_range(const nlohmann::json& gltf, const std::string& node,
                                   const std::string& path) {
  const auto& nodes = gltf["nodes"];
  for (const auto& animation : gltf["animations"]) {
    for (const auto& channel : animation["channels"]) {
      const auto& target = channel["target"];
      if (target["path"] != path || nodes[target["node"].get<std::size_t>()]["name"] != node) {
        continue;
      }
      const auto& sampler = animation["samplers"][channel["sampler"].get<std::size_t>()];
      const auto& accessor = gltf["accessors"][sampler["output"].get<std::size_t>()];
      std::vector<double> range;
      for (std::size_t k = 0; k < accessor["min"].size(); ++k)
        range.push_back(accessor["max"][k].get<double>() - accessor["min"][k].get<double>());
      return range;
    }
  }
  return {};
}

// The bundled 3-axis gantry (sim?robot=gantry) paints the sample's open-loop plan in the plotter
// studio, by the same execution plan, and the replay shows a gantry: its bridge moves along Y
// only, its carriage along X across the canvas, its Z slide up and down, and nothing turns.
TEST(CliArm, TheSimulatedGantryPaintsTheSampleAndItsReplayShowsTheGantry) {
  easel::testing::ScratchDir tmp;
  const auto out = tmp / "job";
  std::ofstream(tmp / "params.json") << R"({"paint": {"rounds": 0}})";
  const Outcome o = run_cli("run " + full_sample_args() + " --arm 'sim?robot=gantry' --params " +
                            (tmp / "params.json").string() + " --out " + out.string());
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const easel::pipeline::JobDirectory dir(out);
  EXPECT_EQ(dir.read_json("manifest.json")["arm"], "sim?robot=gantry");
  const auto ex = dir.read_json("execution.json");
  EXPECT_GT(ex["strokes_planned"].get<int>(), 200);
  EXPECT_EQ(ex["strokes_executed"], ex["strokes_planned"]) << "every stroke painted";
  expect_the_plan_predicts_the_time(ex);

  const auto glb_path = out / "recording.glb";
  const auto gltf = glb_json(glb_path);
  EXPECT_EQ(gltf["asset"]["extras"]["easel"]["strokes_executed"], ex["strokes_executed"]);
  expect_the_validator_accepts(glb_path, tmp.path());
  // Link poses are in the gantry's base frame (z up), metres.
  const auto bridge = animated_range(gltf, "link_bridge", "translation");
  const auto carriage = animated_range(gltf, "link_carriage", "translation");
  const auto slide = animated_range(gltf, "link_z_slide", "translation");
  ASSERT_EQ(bridge.size(), 3U) << "the bridge is animated";
  ASSERT_EQ(carriage.size(), 3U);
  ASSERT_EQ(slide.size(), 3U);
  EXPECT_EQ(bridge[0], 0.0);
  EXPECT_GT(bridge[1], 0.25) << "along Y over the canvas's 300 mm";
  EXPECT_GT(carriage[0], 0.3) << "along X over the canvas's 400 mm";
  EXPECT_GT(slide[2], 0.04) << "the brush down into the pots and up";
  for (const char* link : {"link_bridge", "link_carriage", "link_z_slide", "link_easel_tool"}) {
    for (const double turn : animated_range(gltf, link, "rotation"))
      EXPECT_EQ(turn, 0.0) << link << " turns";
  }
  expect_far_closer_than_bare(dir);
}

// The studio's scene with another arm standing where its own stands and the default brush on that
// arm's flange (scene.tool). Mesh paths made absolute, so the file can live in a scratch folder.
std::filesystem::path foreign_arm_scene(const std::filesystem::path& dir, const nlohmann::json& arm,
                                        const std::string& flange) {
  const auto studio = easel::testing::source_dir() / "assets" / "studio";
  nlohmann::json scene = nlohmann::json::parse(std::ifstream(studio / "scene.json"));
  for (const char* prop : {"table", "pot", "water_cup"}) {
    if (scene[prop].contains("mesh"))
      scene[prop]["mesh"] = (studio / scene[prop]["mesh"].get<std::string>()).string();
  }
  scene["arm"] = arm;
  scene["tool"] = {{"mount_link", flange}};
  const auto file = dir / "scene.json";
  std::ofstream(file) << scene.dump(1);
  return file;
}

void paints_the_sample_with_the_mounted_brush(const std::filesystem::path& scene) {
  const auto dir = scene.parent_path();
  std::ofstream(dir / "params.json") << R"({"paint": {"rounds": 0}})";
  const Outcome o =
      run_cli("run " + full_sample_args() + " --arm sim:" + scene.string() + " --params " +
              (dir / "params.json").string() + " --out " + (dir / "job").string());
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const easel::pipeline::JobDirectory job(dir / "job");
  const auto ex = job.read_json("execution.json");
  EXPECT_GT(ex["strokes_planned"].get<int>(), 200);
  EXPECT_EQ(ex["strokes_executed"], ex["strokes_planned"]);
  std::ifstream glb(dir / "job" / "recording.glb", std::ios::binary);
  std::ostringstream read;
  read << glb.rdbuf();
  const std::string bytes = read.str();
  EXPECT_NE(bytes.find("\"link_easel_tool\""), std::string::npos) << "the brush is in the replay";
  EXPECT_NE(bytes.find("\"visual_easel_tool_1\""), std::string::npos) << "with its bristles";
}

TEST(CliArm, AUr5PaintsTheSampleWithTheDefaultBrushOnItsFlange) {
  EASEL_REQUIRE_SHARED(ur5, "data/ur5");
  easel::testing::ScratchDir tmp;
  paints_the_sample_with_the_mounted_brush(
      foreign_arm_scene(tmp.path(),
                        {{"urdf", (ur5 / "urdf" / "ur5_robot.urdf").string()},
                         {"base_link", "base_link"},
                         {"home_joints_rad", {0.0, -1.57, 1.57, -1.57, -1.57, 0.0}}},
                        "tool0"));
}

TEST(CliArm, APandaPaintsTheSampleWithTheDefaultBrushOnItsHand) {
  EASEL_REQUIRE_SHARED(panda, "data/franka_panda");
  easel::testing::ScratchDir tmp;
  paints_the_sample_with_the_mounted_brush(
      foreign_arm_scene(tmp.path(),
                        {{"urdf", (panda / "urdf" / "panda.urdf").string()},
                         {"base_link", "panda_link0"},
                         {"home_joints_rad", {0.0, 0.2, 0.0, -2.0, 0.0, 2.2, 0.785}}},
                        "panda_hand_tcp"));
}

TEST(CliArm, BadArmIsRefusedNamingTheFlag) {
  easel::testing::ScratchDir tmp;
  const auto out = tmp / "job";
  const Outcome o = run_cli("run " + sample("left.jpg") + " " + sample("right.jpg") +
                            " --arm robot9000 --out " + out.string());
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find("--arm"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("robot9000"), std::string::npos) << o.output;
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
