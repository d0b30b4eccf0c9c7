#include "easel/pipeline/job.hpp"

#include <gtest/gtest.h>

#include <map>
#include <opencv2/imgcodecs.hpp>

#include "easel/pipeline/errors.hpp"
#include "easel/pipeline/params.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::pipeline {
namespace {

// Inverts the left image; fails on request; counts its runs.
class InvertStage final : public Stage {
 public:
  explicit InvertStage(int* runs) : runs_(runs) {}
  [[nodiscard]] std::string name() const override { return "invert"; }
  nlohmann::json configure(const nlohmann::json& section) override {
    ParamReader r(section, name());
    r.read<bool>("fail", fail_);
    r.finish();
    return r.resolved();
  }
  void run(StageContext& ctx) override {
    ++*runs_;
    if (fail_) throw std::runtime_error("asked to fail");
    ctx.write_image("inverted.png", 255 - ctx.dir().read_image("left.png"));
    ctx.metrics()["pixels"] = 12;
  }

 private:
  int* runs_;
  bool fail_ = false;
};

class NeedsBackgroundStage final : public Stage {
 public:
  [[nodiscard]] std::string name() const override { return "bg"; }
  nlohmann::json configure(const nlohmann::json& section) override {
    ParamReader r(section, name());
    r.finish();
    return r.resolved();
  }
  [[nodiscard]] bool applicable(const JobDirectory& dir, std::string& reason) const override {
    reason = "no background pair";
    return dir.has("background_left.png");
  }
  void run(StageContext& /*ctx*/) override {}
};

struct Recorder final : Observer {
  std::vector<std::string> events;
  std::map<std::string, std::vector<std::string>> artifacts;
  void on_stage(const StageEvent& e) override {
    events.push_back(e.stage + ":" + to_string(e.status));
    if (!e.artifacts.empty()) artifacts[e.stage] = e.artifacts;
  }
};

class JobTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cv::Mat img(24, 32, CV_8UC3, cv::Scalar(10, 20, 30));
    cv::imwrite((tmp / "l.png").string(), img);
    cv::imwrite((tmp / "r.png").string(), img);
    cv::imwrite((tmp / "small.png").string(), cv::Mat(16, 20, CV_8UC3, cv::Scalar::all(0)));
    write_file_atomic(tmp / "text.png", std::string("not an image"));
    inputs.left = tmp / "l.png";
    inputs.right = tmp / "r.png";
  }
  StageList stages() {
    StageList s;
    s.push_back(std::make_unique<InvertStage>(&runs));
    s.push_back(std::make_unique<NeedsBackgroundStage>());
    return s;
  }
  testing::ScratchDir tmp;
  JobInputs inputs;
  int runs = 0;
};

TEST_F(JobTest, RunsStagesAndWritesManifest) {
  auto s = stages();
  Recorder rec;
  const auto result = run_job(inputs, s, tmp / "job", rec);
  ASSERT_TRUE(result.succeeded()) << result.error;
  const auto m = JobDirectory(tmp / "job").read_json("manifest.json");
  EXPECT_EQ(m["state"], "succeeded");
  ASSERT_EQ(m["stages"].size(), 3U);
  EXPECT_EQ(m["stages"][0]["name"], "ingest");
  EXPECT_EQ(m["stages"][1]["status"], "succeeded");
  EXPECT_TRUE(m["stages"][1]["ms"].is_number());
  EXPECT_EQ(m["stages"][1]["metrics"]["pixels"], 12);
  EXPECT_EQ(m["stages"][2]["status"], "skipped");
  EXPECT_EQ(m["parameters"]["invert"]["fail"], false) << "defaults are filled in";
  EXPECT_TRUE(std::filesystem::exists(tmp / "job" / "inverted.png"));
  EXPECT_EQ(rec.events.front(), "ingest:running");
  // The file is the typed record, read back to the same record and written to the same JSON.
  EXPECT_EQ(read_manifest(tmp / "job"), result.manifest);
  EXPECT_EQ(to_json(manifest_from_json(m)), m);
}

TEST_F(JobTest, FailedStageIsRecordedAndRerunResumes) {
  inputs.params = {{"invert", {{"fail", true}}}};
  auto s = stages();
  Recorder rec;
  auto result = run_job(inputs, s, tmp / "job", rec);
  EXPECT_FALSE(result.succeeded());
  EXPECT_NE(result.error.find("asked to fail"), std::string::npos);
  auto m = JobDirectory(tmp / "job").read_json("manifest.json");
  EXPECT_EQ(m["state"], "failed");
  EXPECT_EQ(m["stages"][0]["status"], "succeeded");
  EXPECT_EQ(m["stages"][1]["status"], "failed");

  // Same inputs and parameters: ingest is not redone, the failed stage runs again.
  auto s2 = stages();
  Recorder rec2;
  result = run_job(inputs, s2, tmp / "job", rec2);
  EXPECT_FALSE(result.succeeded());
  EXPECT_EQ(rec2.events.front(), "ingest:skipped");
  EXPECT_EQ(runs, 2);
}

// A server killed after a stage's manifest write but before its own record of the stage learns
// the stage's artifacts from the resumed run's "finished earlier" event.
TEST_F(JobTest, ResumedRunNamesTheArtifactsOfStagesItSkips) {
  inputs.params = {{"invert", {{"fail", true}}}};
  auto s = stages();
  Recorder first;
  ASSERT_FALSE(run_job(inputs, s, tmp / "job", first).succeeded());
  auto s2 = stages();
  Recorder resumed;
  ASSERT_FALSE(run_job(inputs, s2, tmp / "job", resumed).succeeded());
  ASSERT_EQ(resumed.events.front(), "ingest:skipped");
  EXPECT_EQ(resumed.artifacts["ingest"], (std::vector<std::string>{"left.png", "right.png"}));
  EXPECT_EQ(resumed.artifacts["ingest"], first.artifacts["ingest"]);
}

TEST_F(JobTest, FinishedArtifactsAreReadFromTheManifest) {
  inputs.params = {{"invert", {{"fail", true}}}};
  auto s = stages();
  Recorder rec;
  ASSERT_FALSE(run_job(inputs, s, tmp / "job", rec).succeeded());
  EXPECT_EQ(finished_artifacts(tmp / "job"), (std::vector<std::string>{"left.png", "right.png"}));
  const nlohmann::json written = JobDirectory(tmp / "job").read_json("manifest.json");

  // A finished stage whose file is gone is not listed; nor is anything of a damaged manifest.
  std::filesystem::remove(tmp / "job" / "right.png");
  EXPECT_TRUE(finished_artifacts(tmp / "job").empty());
  for (const std::string text :
       {"", "[]", "{\"stages\": 3}", "{\"stages\": [1, {\"status\": 2}]}",
        "{\"stages\": [{\"status\": \"succeeded\", \"artifacts\": [\"../x\"]}]}",
        "{\"stages\": [{\"status\": \"succeeded\", \"artifacts\": \"left.png\"}]}"}) {
    write_file_atomic(tmp / "job" / "manifest.json", text);
    EXPECT_TRUE(finished_artifacts(tmp / "job").empty()) << text;
  }
  // A manifest that is not one (no format, no state) lists nothing; the job's own does.
  write_file_atomic(
      tmp / "job" / "manifest.json",
      std::string(R"({"stages": [{"status": "succeeded", "artifacts": ["left.png"]}]})"));
  EXPECT_TRUE(finished_artifacts(tmp / "job").empty());
  nlohmann::json one_stage = written;
  one_stage["stages"] = nlohmann::json::parse(
      R"([{"name": "ingest", "status": "succeeded", "artifacts": ["left.png"]}])");
  write_file_atomic(tmp / "job" / "manifest.json", one_stage.dump());
  EXPECT_EQ(finished_artifacts(tmp / "job"), std::vector<std::string>{"left.png"});
  EXPECT_TRUE(finished_artifacts(tmp / "nowhere").empty());
}

TEST_F(JobTest, FinishedJobRerunsNothing) {
  auto s = stages();
  Recorder rec;
  ASSERT_TRUE(run_job(inputs, s, tmp / "job", rec).succeeded());
  ASSERT_TRUE(run_job(inputs, s, tmp / "job", rec).succeeded());
  EXPECT_EQ(runs, 1);
}

TEST_F(JobTest, DifferentJobInSameFolderIsRefusedUnlessForced) {
  auto s = stages();
  Recorder rec;
  ASSERT_TRUE(run_job(inputs, s, tmp / "job", rec).succeeded());
  inputs.right = tmp / "l.png";  // same bytes: same job
  EXPECT_NO_THROW((void)run_job(inputs, s, tmp / "job", rec));
  cv::imwrite((tmp / "r2.png").string(), cv::Mat(24, 32, CV_8UC3, cv::Scalar::all(1)));
  inputs.right = tmp / "r2.png";
  EXPECT_THROW((void)run_job(inputs, s, tmp / "job", rec), InputError);
  RunOptions force;
  force.force = true;
  EXPECT_TRUE(run_job(inputs, s, tmp / "job", rec, force).succeeded());
}

void expect_input_error(const JobInputs& in, StageList& s, const std::filesystem::path& out,
                        const std::string& input, const std::string& reason_part) {
  Recorder rec;
  try {
    (void)run_job(in, s, out, rec);
    FAIL() << "expected InputError for " << input;
  } catch (const InputError& e) {
    EXPECT_EQ(e.input(), input) << e.what();
    EXPECT_NE(std::string(e.what()).find(reason_part), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(out)) << "no job directory may be left behind";
}

TEST_F(JobTest, BadInputsAreRefusedBeforeAnythingIsWritten) {
  auto s = stages();
  JobInputs in = inputs;
  in.left = tmp / "missing.png";
  expect_input_error(in, s, tmp / "job", "left", "not found");
  in = inputs;
  in.right = tmp / "text.png";
  expect_input_error(in, s, tmp / "job", "right", "not an image");
  in = inputs;
  in.right = tmp / "small.png";
  expect_input_error(in, s, tmp / "job", "right", "but left is 32x24");
  // Over the width limit: refused from the header, before decoding, naming the file and limit.
  in = inputs;
  cv::imwrite((tmp / "wide.png").string(), cv::Mat(16, 9000, CV_8UC3, cv::Scalar::all(3)));
  in.left = tmp / "wide.png";
  expect_input_error(in, s, tmp / "job", "left",
                     (tmp / "wide.png").string() + ": PNG is 9000x16; the limit is 8192x8192");
  in = inputs;
  in.background_left = tmp / "l.png";
  expect_input_error(in, s, tmp / "job", "background_right", "both");
  in = inputs;
  in.calibration = tmp / "text.png";
  expect_input_error(in, s, tmp / "job", "calibration", "");
}

TEST_F(JobTest, BadParametersAreRefusedBeforeAnythingIsWritten) {
  auto s = stages();
  Recorder rec;
  inputs.params = {{"invrt", nlohmann::json::object()}};
  EXPECT_THROW((void)run_job(inputs, s, tmp / "job", rec), ParamError);
  inputs.params = {{"invert", {{"fail", "yes"}}}};
  EXPECT_THROW((void)run_job(inputs, s, tmp / "job", rec), ParamError);
  EXPECT_FALSE(std::filesystem::exists(tmp / "job"));
}

TEST_F(JobTest, GreyAnd16BitInputsAreConvertedAndRecorded) {
  cv::Mat grey16(24, 32, CV_16UC1, cv::Scalar(65535));
  cv::imwrite((tmp / "g16.png").string(), grey16);
  inputs.left = tmp / "g16.png";
  auto s = stages();
  Recorder rec;
  ASSERT_TRUE(run_job(inputs, s, tmp / "job", rec).succeeded());
  const JobDirectory dir(tmp / "job");
  const cv::Mat left = dir.read_image("left.png");
  EXPECT_EQ(left.type(), CV_8UC3);
  EXPECT_EQ(left.at<cv::Vec3b>(0, 0), cv::Vec3b(255, 255, 255));
  const auto m = dir.read_json("manifest.json");
  EXPECT_EQ(m["inputs"]["left"]["conversions"].size(), 2U);
}

TEST_F(JobTest, PngUploadsAreStoredAsTheyCameAndOthersAsTheirDecodedImage) {
  // A PNG written at the slowest, smallest setting: a re-encoded copy would differ in its bytes.
  cv::Mat scene(24, 32, CV_8UC3);
  cv::randu(scene, 0, 255);
  cv::imwrite((tmp / "best.png").string(), scene, {cv::IMWRITE_PNG_COMPRESSION, 9});
  cv::imwrite((tmp / "scene.jpg").string(), scene);
  inputs.left = tmp / "best.png";
  inputs.right = tmp / "scene.jpg";
  auto s = stages();
  Recorder rec;
  ASSERT_TRUE(run_job(inputs, s, tmp / "job", rec).succeeded());
  EXPECT_EQ(read_file(tmp / "job" / "left.png"), read_file(tmp / "best.png"));
  const cv::Mat right = cv::imread((tmp / "job" / "right.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat jpeg = cv::imread((tmp / "scene.jpg").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(right.type(), CV_8UC3);
  EXPECT_EQ(cv::norm(right, jpeg, cv::NORM_INF), 0.0) << "the decoded JPEG, losslessly";
}

TEST_F(JobTest, CancelStopsBetweenStages) {
  auto s = stages();
  Recorder rec;
  JobControl control;
  control.request_cancel();
  RunOptions o;
  o.control = &control;
  const auto r = run_job(inputs, s, tmp / "job", rec, o);
  EXPECT_FALSE(r.succeeded());
  EXPECT_EQ(r.manifest.state, ManifestState::cancelled);
  EXPECT_EQ(runs, 0);
}

TEST(LoadParamsFile, ReportsParseErrors) {
  testing::ScratchDir tmp;
  write_file_atomic(tmp / "p.json", std::string("{ \"a\": "));
  EXPECT_THROW((void)load_params_file(tmp / "p.json"), ParamError);
  write_file_atomic(tmp / "q.json", std::string("[1]"));
  EXPECT_THROW((void)load_params_file(tmp / "q.json"), ParamError);
  EXPECT_THROW((void)load_params_file(tmp / "none.json"), ParamError);
  // A number beyond double is nlohmann's out_of_range, not parse_error (fuzz finding).
  write_file_atomic(tmp / "r.json", std::string(R"({"trimap": {"smoothing_radius": 1e3000}})"));
  EXPECT_THROW((void)load_params_file(tmp / "r.json"), ParamError);
}

}  // namespace
}  // namespace easel::pipeline
