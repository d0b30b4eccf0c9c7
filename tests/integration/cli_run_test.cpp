// `easel run` as a user runs it: the real binary, real files, the bundled sample.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "cli_support.hpp"
#include "easel/core/folder_lock.hpp"
#include "easel/pipeline/job_directory.hpp"
#include "easel/testing/test_support.hpp"

namespace {

using easel::testing::cli::full_sample_args;
using easel::testing::cli::Outcome;
using easel::testing::cli::run_cli;
using easel::testing::cli::run_shell;
using easel::testing::cli::sample;
using easel::testing::cli::sample_pair;

int count_lines(const std::string& s) {
  int n = 0;
  for (const char c : s)
    n += c == '\n' ? 1 : 0;
  return n;
}

class CliRun : public ::testing::Test {
 protected:
  void expect_refused(const std::string& args, const std::string& must_mention) {
    const auto out = tmp / "job";
    const Outcome o = run_cli("run " + args + " --out " + out.string());
    EXPECT_NE(o.exit_code, 0) << o.output;
    EXPECT_EQ(count_lines(o.output), 1) << "one line saying which input and why:\n" << o.output;
    EXPECT_NE(o.output.find(must_mention), std::string::npos) << o.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << "no partial job directory may be left";
  }
  easel::testing::ScratchDir tmp;
};

TEST_F(CliRun, VersionAndHelp) {
  EXPECT_EQ(run_cli("--version").exit_code, 0);
  const Outcome help = run_cli("run --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("--background-left"), std::string::npos);
}

// The stereo pair alone, as most people have it: the rough mask comes from depth, the job paints,
// and the mask still matches the sample's truth.
TEST_F(CliRun, ThePairWithoutTheEmptyScenePaintsTheObject) {
  const auto out = tmp / "job";
  const auto params = tmp / "params.json";
  std::ofstream(params) << R"({"plan": {"radii_mm": [12]}, "paint": {"rounds": 0}})";
  const Outcome o = run_cli("run " + sample_pair() + " --calibration " + sample("stereo.yml") +
                            " --params " + params.string() + " --out " + out.string());
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("easel: job finished; artifacts"), std::string::npos) << o.output;
  const easel::pipeline::JobDirectory dir(out);
  const auto m = dir.read_json("manifest.json");
  EXPECT_EQ(m["painted"], true);
  EXPECT_EQ(m["stages"][3]["metrics"]["method"], "depth-only");
  ASSERT_TRUE(dir.has("canvas.png"));
  const cv::Mat mask = dir.read_image("mask.png") > 127;
  const cv::Mat truth = cv::imread(sample("mask_gt.png"), cv::IMREAD_GRAYSCALE) > 127;
  EXPECT_GE(static_cast<double>(cv::countNonZero(mask & truth)) / cv::countNonZero(mask | truth),
            0.9);
}

// Nothing painted is said on the last line, with the reason, and in the manifest.
TEST_F(CliRun, AJobThatPaintsNothingSaysSoOnItsLastLine) {
  const auto out = tmp / "job";
  const auto params = tmp / "params.json";
  std::ofstream(params) << R"({"background": {"method": "empty-scene"}})";
  const Outcome o =
      run_cli("run " + sample_pair() + " --params " + params.string() + " --out " + out.string());
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const auto last = o.output.substr(o.output.rfind('\n', o.output.size() - 2) + 1);
  EXPECT_EQ(last.rfind("easel: job finished, but NOTHING WAS PAINTED: stage 'background' was "
                       "skipped: method",
                       0),
            0U)
      << last;
  const auto m = easel::pipeline::JobDirectory(out).read_json("manifest.json");
  EXPECT_EQ(m["state"], "succeeded");
  EXPECT_EQ(m["painted"], false);
  EXPECT_NE(m["nothing_painted"].get<std::string>().find("needs an empty-scene pair"),
            std::string::npos);
}

TEST_F(CliRun, SampleJobWritesManifestWithEveryStageTimed) {
  const auto out = tmp / "job";
  const Outcome o = run_cli("run " + full_sample_args() + " --out " + out.string());
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const easel::pipeline::JobDirectory dir(out);
  const auto m = dir.read_json("manifest.json");
  EXPECT_EQ(m["state"], "succeeded");
  ASSERT_GE(m["stages"].size(), 1U);
  for (const auto& stage : m["stages"]) {
    EXPECT_TRUE(stage["status"] == "succeeded" || stage["status"] == "skipped") << stage.dump();
    if (stage["status"] == "succeeded") {
      EXPECT_TRUE(stage["ms"].is_number()) << stage.dump();
      for (const auto& a : stage["artifacts"])
        EXPECT_TRUE(dir.has(a.get<std::string>())) << a;
    }
  }
  EXPECT_EQ(m["inputs"]["left"]["width"], 640);

  // The object is found: the segmentation matches the sample's ground truth, and paint lands on it.
  if (dir.has("mask.png")) {
    const cv::Mat mask = dir.read_image("mask.png") > 127;
    const cv::Mat truth = cv::imread(sample("mask_gt.png"), cv::IMREAD_GRAYSCALE) > 127;
    ASSERT_EQ(mask.size(), truth.size());
    const double inter = cv::countNonZero(mask & truth);
    const double uni = cv::countNonZero(mask | truth);
    EXPECT_GE(inter / uni, 0.95) << "mask IoU against mask_gt.png";
  }
  EXPECT_EQ(m["painted"], true);
  EXPECT_FALSE(m.contains("nothing_painted"));
  EXPECT_TRUE(m["versions"].contains("easel"));
  // Plain lines when not on a terminal: no carriage-return redraws.
  EXPECT_EQ(o.output.find('\r'), std::string::npos);

  // Running again resumes: every stage is reported as finished earlier.
  const Outcome again = run_cli("run " + full_sample_args() + " --out " + out.string());
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("resuming"), std::string::npos) << again.output;
}

TEST_F(CliRun, MissingFile) {
  expect_refused(sample("left.jpg") + " nowhere.png", "right");
}

TEST_F(CliRun, NotAnImage) {
  std::ofstream(tmp / "notes.png") << "hello";
  expect_refused(sample("left.jpg") + " " + (tmp / "notes.png").string(), "not an image");
}

// A decompression bomb: a PNG header claiming 30000 x 30000 pixels (3.6 GB decoded) and no data.
// Refused from its header, naming the file and the limit, before any decoder sees it.
TEST_F(CliRun, ImageOverTheLimitIsRefusedFromItsHeader) {
  std::string png("\x89PNG\r\n\x1a\n\x00\x00\x00\x0dIHDR\x00\x00\x75\x30\x00\x00\x75\x30", 24);
  png += std::string("\x08\x02\x00\x00\x00\x00\x00\x00\x00", 9);
  const auto bomb = tmp / "bomb.png";
  std::ofstream(bomb, std::ios::binary) << png;
  expect_refused(bomb.string() + " " + sample("right.jpg"), bomb.string());
  expect_refused(bomb.string() + " " + sample("right.jpg"), "30000x30000; the limit is 8192x8192");
}

TEST_F(CliRun, SizesDiffer) {
  cv::imwrite((tmp / "small.png").string(), cv::Mat(20, 20, CV_8UC3, cv::Scalar::all(9)));
  expect_refused(sample("left.jpg") + " " + (tmp / "small.png").string(),
                 "is 20x20 but left is 640x480");
}

TEST_F(CliRun, UnreadableParams) {
  std::ofstream(tmp / "p.json") << "{\"trimap\": ";
  expect_refused(sample_pair() + " --params " + (tmp / "p.json").string(), "params");
}

TEST_F(CliRun, UnknownParameterName) {
  std::ofstream(tmp / "p.json") << "{\"no_such_stage\": {\"x\": 1}}";
  expect_refused(sample_pair() + " --params " + (tmp / "p.json").string(), "no_such_stage");
}

TEST_F(CliRun, ParamsNestedAHundredThousandLevelsAreRefusedInOneLine) {
  // This nesting crashed `easel run` (rc 139) when the error message printed the value.
  std::ofstream(tmp / "p.json") << "{\"trimap\": {\"erosions\": " << std::string(120000, '[')
                                << std::string(120000, ']') << "}}";
  expect_refused(sample_pair() + " --params " + (tmp / "p.json").string(), "nested deeper than");
}

TEST_F(CliRun, AJobDirectoryInUseByAnotherRunIsRefusedNamingIt) {
  const auto out = tmp / "job";
  std::filesystem::create_directories(out);
  // What a running `easel run` holds (pipeline/src/job.cpp); this process plays the other run.
  const auto held = easel::core::FolderLock::acquire(out / ".easel-lock", "easel pid 4242");
  const Outcome o = run_cli("run " + full_sample_args() + " --out " + out.string());
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_EQ(count_lines(o.output), 1) << o.output;
  EXPECT_NE(o.output.find("in use by another process (easel pid 4242)"), std::string::npos)
      << o.output;
  EXPECT_FALSE(std::filesystem::exists(out / "manifest.json"));
}

// Ctrl+C reaches the job through its one cancellation token: the run stops at the next
// checkpoint, says so, and leaves a resumable job directory.
TEST_F(CliRun, CtrlCCancelsTheJobAndLeavesItResumable) {
  const auto out = tmp / "job";
  // The handler is installed before the job directory is made: once the manifest exists, an
  // interrupt is the job's to handle.
  const std::string script = std::string(easel::testing::cli::cli_path()) + " run " +
                             full_sample_args() + " --out " + out.string() +
                             " & pid=$!; while [ ! -f " + (out / "manifest.json").string() +
                             " ]; do sleep 0.01; done; kill -INT $pid; wait $pid; echo exit=$?";
  const Outcome o = run_shell("sh -c '" + script + "'");
  EXPECT_NE(o.output.find("exit=1"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("cancelled"), std::string::npos) << o.output;
  const auto manifest = easel::pipeline::JobDirectory(out).read_json("manifest.json");
  EXPECT_EQ(manifest["state"], "cancelled") << manifest.dump(2);
  const Outcome resumed = run_cli("run " + full_sample_args() + " --out " + out.string());
  EXPECT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("resuming"), std::string::npos) << resumed.output;
}

TEST_F(CliRun, OnlyOneBackgroundImage) {
  expect_refused(sample_pair() + " --background-left " + sample("background_left.jpg"),
                 "background_right");
}

double iou_with_truth(const std::filesystem::path& job) {
  const cv::Mat mask = easel::pipeline::JobDirectory(job).read_image("mask.png") > 127;
  const cv::Mat truth = cv::imread(sample("mask_gt.png"), cv::IMREAD_GRAYSCALE) > 127;
  return static_cast<double>(cv::countNonZero(mask & truth)) / cv::countNonZero(mask | truth);
}

// No empty scene and no rough mask (method empty-scene is skipped): a box alone marks the object.
TEST_F(CliRun, ABoxAloneMarksTheObjectWhenThereIsNoRoughMask) {
  const auto out = tmp / "job";
  const auto params = tmp / "params.json";
  std::ofstream(params) << R"({"background": {"method": "empty-scene"},
                               "plan": {"radii_mm": [12]}, "paint": {"rounds": 0}})";
  const Outcome o =
      run_cli("run " + sample_pair() + " --calibration " + sample("stereo.yml") + " --params " +
              params.string() + " --box 205,85,210,315 --out " + out.string());
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("easel: job finished; artifacts"), std::string::npos) << o.output;
  const auto m = easel::pipeline::JobDirectory(out).read_json("manifest.json");
  EXPECT_EQ(m["painted"], true);
  EXPECT_EQ(m["stages"][3]["status"], "skipped");
  EXPECT_EQ(m["stages"][4]["metrics"]["rough_mask"], "none");
  EXPECT_GE(iou_with_truth(out), 0.8);
}

// A rerun with scribbles: the stages before the trimap are the parent's, linked not recomputed;
// background scribbles across the vase's middle take it out of the mask.
TEST_F(CliRun, ARerunWithScribblesReusesTheStagesBeforeTheTrimap) {
  const auto parent = tmp / "parent";
  const auto params = tmp / "params.json";
  std::ofstream(params) << R"({"plan": {"radii_mm": [12]}, "paint": {"rounds": 0}})";
  ASSERT_EQ(run_cli("run " + sample_pair() + " --calibration " + sample("stereo.yml") +
                    " --params " + params.string() + " --out " + parent.string())
                .exit_code,
            0);
  const cv::Mat view = easel::pipeline::JobDirectory(parent).read_image("view.png");
  cv::Mat scribbles(view.size(), CV_8UC1, cv::Scalar(128));
  cv::rectangle(scribbles, cv::Rect(0, 0, view.cols, 240), cv::Scalar(0), cv::FILLED);
  const auto marks = tmp / "marks.png";
  ASSERT_TRUE(cv::imwrite(marks.string(), scribbles));
  const auto child = tmp / "child";
  const Outcome o = run_cli("run --from " + parent.string() + " --scribbles " + marks.string() +
                            " --out " + child.string());
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("4 stage(s) reused, from 'trimap' on again (the guidance changed)"),
            std::string::npos)
      << o.output;
  const auto m = easel::pipeline::JobDirectory(child).read_json("manifest.json");
  EXPECT_EQ(m["parent"], "parent");
  EXPECT_EQ(m["stages"][2]["reused_from"], "parent");
  EXPECT_FALSE(m["stages"][4].contains("reused_from"));
  const cv::Mat mask = easel::pipeline::JobDirectory(child).read_image("mask.png");
  EXPECT_EQ(cv::countNonZero(mask.rowRange(0, 240)), 0) << "above the line is background";
  EXPECT_GT(cv::countNonZero(mask.rowRange(240, mask.rows)), 0);
  // A stage that does not exist is refused before anything is written.
  expect_refused("--from " + parent.string() + " --from-stage nope", "from_stage");
}

TEST_F(CliRun, ABadBoxIsRefusedNamingIt) {
  expect_refused(sample_pair() + " --box 1,2,3", "box");
  expect_refused(sample_pair() + " --box 5000,0,10,10", "does not overlap");
}

TEST_F(CliRun, MissingRequiredArgument) {
  const Outcome o = run_cli("run " + sample("left.jpg"));
  EXPECT_NE(o.exit_code, 0);
  EXPECT_NE(o.output.find("right"), std::string::npos) << o.output;
}

}  // namespace
