// The stereo stages (rectify, disparity, background, trimap) run as a job on project-made pairs.

#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "../../src/stages/stages.hpp"
#include "easel/perception/stereo_calibration.hpp"
#include "easel/pipeline/admission.hpp"
#include "easel/pipeline/errors.hpp"
#include "easel/pipeline/job.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::pipeline {
namespace {

cv::Mat texture(cv::Size size, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat noise(size, CV_8UC3);
  rng.fill(noise, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(256));
  cv::GaussianBlur(noise, noise, {0, 0}, 0.8);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  return noise;
}

// Left and right views of a textured wall at disparity `wall`, with (when `object` is non-empty) a
// textured disc at disparity `near` in front of it.
struct Views {
  cv::Mat left, right;
};
Views render(cv::Size size, const cv::Mat& object, int wall, int near) {
  const cv::Mat back = texture({size.width + 64, size.height}, 1U);
  const cv::Mat front = texture({size.width + 64, size.height}, 2U);
  Views v{cv::Mat(size, CV_8UC3), cv::Mat(size, CV_8UC3)};
  auto inside = [&](int x, int y) {
    return !object.empty() && x < size.width && object.at<unsigned char>(y, x) != 0;
  };
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      v.left.at<cv::Vec3b>(y, x) =
          inside(x, y) ? front.at<cv::Vec3b>(y, x) : back.at<cv::Vec3b>(y, x);
      v.right.at<cv::Vec3b>(y, x) =
          inside(x + near, y) ? front.at<cv::Vec3b>(y, x + near) : back.at<cv::Vec3b>(y, x + wall);
    }
  }
  return v;
}

StageList stereo_stages() {
  StageList s;
  s.push_back(stages::make_rectify_stage());
  s.push_back(stages::make_disparity_stage());
  s.push_back(stages::make_background_stage());
  s.push_back(stages::make_trimap_stage());
  return s;
}

class StereoStagesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    object = cv::Mat::zeros(size, CV_8U);
    cv::circle(object, {170, 120}, 60, cv::Scalar(255), cv::FILLED);
    const Views scene = render(size, object, 6, 18);
    const Views empty = render(size, {}, 6, 0);
    cv::imwrite((tmp / "l.png").string(), scene.left);
    cv::imwrite((tmp / "r.png").string(), scene.right);
    cv::imwrite((tmp / "bl.png").string(), empty.left);
    cv::imwrite((tmp / "br.png").string(), empty.right);
    inputs.left = tmp / "l.png";
    inputs.right = tmp / "r.png";
    inputs.params = {{"disparity", {{"num_disparities", 32}}}};
  }
  const cv::Size size{320, 240};
  cv::Mat object;
  testing::ScratchDir tmp;
  JobInputs inputs;
  Observer quiet;
};

TEST_F(StereoStagesTest, FullChainWritesTheMaskAndTrimap) {
  inputs.background_left = tmp / "bl.png";
  inputs.background_right = tmp / "br.png";
  auto s = stereo_stages();
  const auto result = run_job(inputs, s, tmp / "job", quiet);
  ASSERT_TRUE(result.succeeded()) << result.error;
  const JobDirectory dir(tmp / "job");
  for (const char* name :
       {"view.png", "rectified_right.png", "background_view.png", "disparity.png",
        "disparity_raw.png", "background_disparity_raw.png", "rough_mask.png", "trimap.png"}) {
    EXPECT_TRUE(dir.has(name)) << name;
  }
  const cv::Mat raw = dir.read_image("disparity_raw.png");
  EXPECT_EQ(raw.type(), CV_16UC1);
  EXPECT_NEAR(raw.at<unsigned short>(120, 170) / 16.0, 18.0, 0.5);
  const cv::Mat mask = dir.read_image("rough_mask.png");
  const double iou = static_cast<double>(cv::countNonZero(mask & object)) /
                     static_cast<double>(cv::countNonZero(mask | object));
  EXPECT_GT(iou, 0.9);
  const cv::Mat trimap = dir.read_image("trimap.png");
  EXPECT_EQ(cv::countNonZero((trimap != 0) & (trimap != 128) & (trimap != 255)), 0);
  EXPECT_EQ(cv::countNonZero((trimap == 255) & ~object), 0) << "sure foreground outside the object";
  EXPECT_EQ(cv::countNonZero((trimap == 0) & object), 0) << "sure background inside the object";
  const auto stages = to_json(result.manifest)["stages"];
  EXPECT_EQ(stages[1]["metrics"]["rectified"], false);
  EXPECT_EQ(stages[4]["metrics"]["erosions"], 5);
  EXPECT_EQ(to_json(result.manifest)["parameters"]["disparity"]["matcher"], "sgbm_3way");
}

TEST_F(StereoStagesTest, WithoutEmptySceneTheRoughMaskComesFromDepthAlone) {
  auto s = stereo_stages();
  const auto result = run_job(inputs, s, tmp / "job", quiet);
  ASSERT_TRUE(result.succeeded()) << result.error;
  const auto stages = to_json(result.manifest)["stages"];
  EXPECT_EQ(stages[3]["status"], "succeeded") << stages[3].dump();
  EXPECT_EQ(stages[3]["metrics"]["method"], "depth-only");
  ASSERT_EQ(stages[3]["metrics"]["support_planes"].size(), 1U) << "the wall";
  EXPECT_NEAR(stages[3]["metrics"]["support_planes"][0]["disparity_at_origin"].get<double>(), 6.0,
              0.5);
  EXPECT_EQ(stages[4]["status"], "succeeded") << stages[4].dump();
  const JobDirectory dir(tmp / "job");
  EXPECT_TRUE(dir.has("support_planes.png"));
  EXPECT_TRUE(dir.has("trimap.png"));
  const cv::Mat mask = dir.read_image("rough_mask.png");
  const double iou = static_cast<double>(cv::countNonZero(mask & object)) /
                     static_cast<double>(cv::countNonZero(mask | object));
  EXPECT_GT(iou, 0.9);
}

TEST_F(StereoStagesTest, MethodEmptySceneWithoutThePairIsSkippedWithItsReason) {
  inputs.params["background"] = {{"method", "empty-scene"}};
  auto s = stereo_stages();
  const auto result = run_job(inputs, s, tmp / "job", quiet);
  ASSERT_TRUE(result.succeeded()) << result.error;
  const auto stages = to_json(result.manifest)["stages"];
  EXPECT_EQ(stages[3]["status"], "skipped");
  EXPECT_NE(stages[3]["reason"].get<std::string>().find("needs an empty-scene pair"),
            std::string::npos);
  EXPECT_EQ(stages[4]["status"], "skipped");
  EXPECT_NE(stages[4]["reason"].get<std::string>().find("no rough_mask.png"), std::string::npos);
  EXPECT_FALSE(JobDirectory(tmp / "job").has("trimap.png"));
  // Succeeded, and says plainly that nothing was painted and why: the first skipped stage.
  EXPECT_EQ(to_json(result.manifest)["painted"], false);
  EXPECT_EQ(result.nothing_painted.rfind("stage 'background' was skipped: method", 0), 0U)
      << result.nothing_painted;
  EXPECT_EQ(to_json(result.manifest)["nothing_painted"], result.nothing_painted);
}

TEST(NothingPainted, NoStrokesThenTheFirstSkippedStageThenAPlanNotExecutedOrEmptyThenNoPaintStage) {
  const auto paint = [](int planned, int executed) {
    StageRecord r = StageRecord::of("paint", StageState::succeeded);
    r.metrics = {{"strokes_planned", planned}, {"strokes_executed", executed}};
    return r;
  };
  const auto skipped = [](const std::string& name, const std::string& reason) {
    StageRecord r = StageRecord::of(name, StageState::skipped);
    r.reason = reason;
    return r;
  };
  Manifest m;
  m.stages = {StageRecord::of("segment", StageState::succeeded), paint(12, 12)};
  EXPECT_EQ(nothing_painted_reason(m), "");
  m.stages[1] = paint(0, 0);
  EXPECT_NE(nothing_painted_reason(m).find("the plan has no strokes (0 planned)"),
            std::string::npos);
  // A plan whose strokes the arm did not execute is not an empty plan.
  m.stages[1] = paint(274, 0);
  EXPECT_EQ(nothing_painted_reason(m),
            "none of the 274 planned strokes was executed (see execution.json)");
  m.stages[0] = skipped("segment", "no trimap.png");
  EXPECT_EQ(nothing_painted_reason(m), "stage 'segment' was skipped: no trimap.png");
  m.stages = {StageRecord::of("segment", StageState::succeeded)};
  EXPECT_EQ(nothing_painted_reason(m), "this job's stages do not include paint");
  // A skipped stage the job did without (the guidance marked the object) is not the news.
  m.stages = {skipped("background", "no empty scene"), paint(3, 3)};
  EXPECT_EQ(nothing_painted_reason(m), "");
}

TEST_F(StereoStagesTest, MethodDepthOnlyIgnoresTheEmptyScene) {
  inputs.background_left = tmp / "bl.png";
  inputs.background_right = tmp / "br.png";
  inputs.params["background"] = {{"method", "depth-only"}};
  auto s = stereo_stages();
  const auto result = run_job(inputs, s, tmp / "job", quiet);
  ASSERT_TRUE(result.succeeded()) << result.error;
  EXPECT_EQ(to_json(result.manifest)["stages"][3]["metrics"]["method"], "depth-only");
}

TEST_F(StereoStagesTest, AnUnknownMethodIsRefusedByName) {
  inputs.params["background"] = {{"method", "magic"}};
  auto s = stereo_stages();
  try {
    (void)run_job(inputs, s, tmp / "job", quiet);
    FAIL() << "method magic was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("background.method"), std::string::npos) << e.what();
  }
}

perception::StereoCalibration simple_calibration(cv::Size size) {
  perception::StereoCalibration c;
  c.image_size = size;
  c.M1 = (cv::Mat_<double>(3, 3) << 300, 0, size.width / 2.0, 0, 300, size.height / 2.0, 0, 0, 1);
  c.M2 = c.M1.clone();
  c.D1 = cv::Mat::zeros(1, 5, CV_64F);
  c.D2 = cv::Mat::zeros(1, 5, CV_64F);
  c.R = cv::Mat::eye(3, 3, CV_64F);
  c.T = (cv::Mat_<double>(3, 1) << -0.1, 0, 0);
  perception::compute_rectification(c);
  return c;
}

TEST_F(StereoStagesTest, CalibrationIsAppliedAndItsImageSizeChecked) {
  perception::write_stereo_calibration(tmp / "ok.yml", simple_calibration(size));
  inputs.calibration = tmp / "ok.yml";
  auto s = stereo_stages();
  auto result = run_job(inputs, s, tmp / "job", quiet);
  ASSERT_TRUE(result.succeeded()) << result.error;
  EXPECT_EQ(to_json(result.manifest)["stages"][1]["metrics"]["rectified"], true);

  perception::write_stereo_calibration(tmp / "wrong.yml", simple_calibration({640, 480}));
  inputs.calibration = tmp / "wrong.yml";
  auto s2 = stereo_stages();
  // Refused before the job directory exists (pipeline::check_calibration), not in the rectify
  // stage.
  try {
    (void)run_job(inputs, s2, tmp / "job2", quiet);
    ADD_FAILURE() << "a calibration for another image size was admitted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.input(), "calibration");
    EXPECT_NE(
        std::string(e.what()).find(
            "the stereo pair: size 320x240 differs from the calibration's image size 640x480"),
        std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(tmp / "job2"));
}

struct LogRecorder final : Observer {
  void on_log(LogLevel level, const std::string& message) override {
    if (level == LogLevel::warning) warnings.push_back(message);
  }
  std::vector<std::string> warnings;
};

// A good pair loses little (occlusions, the strip left of the search range) and says nothing.
// A scene nearer than the range reaches loses most of the picture: the job still runs (some of it
// is valid), but the disparity stage warns, in the log and its metrics, and says what to try.
TEST_F(StereoStagesTest, MuchMissingDisparityIsAWarningThatSaysWhatToTry) {
  auto s = stereo_stages();
  LogRecorder good;
  const auto fine = run_job(inputs, s, tmp / "fine", good);
  ASSERT_TRUE(fine.succeeded()) << fine.error;
  EXPECT_LT(to_json(fine.manifest)["stages"][2]["metrics"]["invalid_fraction"].get<double>(), 0.35);
  EXPECT_FALSE(to_json(fine.manifest)["stages"][2]["metrics"].contains("warning"));
  EXPECT_TRUE(good.warnings.empty());

  // The wall at disparity 48 and the disc at 60, searched over [0, 32).
  const Views near = render(size, object, 48, 60);
  cv::imwrite((tmp / "nl.png").string(), near.left);
  cv::imwrite((tmp / "nr.png").string(), near.right);
  inputs.left = tmp / "nl.png";
  inputs.right = tmp / "nr.png";
  auto s2 = stereo_stages();
  LogRecorder bad;
  const auto result = run_job(inputs, s2, tmp / "near", bad);
  const auto metrics = to_json(result.manifest)["stages"][2]["metrics"];
  ASSERT_TRUE(metrics.contains("invalid_fraction")) << to_json(result.manifest).dump();
  EXPECT_GT(metrics["invalid_fraction"].get<double>(), 0.35);
  // The disparity stage's, then the depth-only background's: the valid pixels left form no plane.
  ASSERT_EQ(bad.warnings.size(), 2U);
  EXPECT_EQ(metrics["warning"], bad.warnings[0]);
  EXPECT_NE(bad.warnings[1].find("no support plane"), std::string::npos) << bad.warnings[1];
  EXPECT_NE(bad.warnings[0].find("the disparity is missing on "), std::string::npos)
      << bad.warnings[0];
  EXPECT_NE(bad.warnings[0].find("num_disparities"), std::string::npos) << bad.warnings[0];
  std::printf("[figures] near scene: %s\n", bad.warnings[0].c_str());
}

TEST_F(StereoStagesTest, TexturelessPairSaysDisparityIsInvalidEverywhere) {
  const cv::Mat flat(size, CV_8UC3, cv::Scalar(80, 90, 100));
  cv::imwrite((tmp / "flat.png").string(), flat);
  inputs.left = inputs.right = tmp / "flat.png";
  auto s = stereo_stages();
  const auto result = run_job(inputs, s, tmp / "job", quiet);
  EXPECT_FALSE(result.succeeded());
  EXPECT_NE(result.error.find("invalid everywhere"), std::string::npos) << result.error;
}

TEST_F(StereoStagesTest, EmptySceneEqualToSceneSaysNoObject) {
  inputs.background_left = tmp / "l.png";
  inputs.background_right = tmp / "r.png";
  auto s = stereo_stages();
  const auto result = run_job(inputs, s, tmp / "job", quiet);
  EXPECT_FALSE(result.succeeded());
  EXPECT_NE(result.error.find("found no object"), std::string::npos) << result.error;
}

TEST_F(StereoStagesTest, BadParametersAreRefusedNamingTheField) {
  auto expect_field = [&](const nlohmann::json& params, const std::string& field) {
    inputs.params = params;
    auto s = stereo_stages();
    try {
      (void)run_job(inputs, s, tmp / "job", quiet);
      ADD_FAILURE() << "no error for " << params.dump();
    } catch (const ParamError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
    }
  };
  expect_field({{"disparity", {{"num_disparities", 40}}}}, "disparity.num_disparities");
  expect_field({{"disparity", {{"matcher", "sgm"}}}}, "disparity.matcher");
  expect_field({{"disparity", {{"matcher", "bm"}, {"block_size", 3}}}}, "disparity");
  expect_field({{"background", {{"margin", -1.0}}}}, "background.margin");
  expect_field({{"background", {{"workspace_min_depth", 0.5}}}}, "background.workspace_max_depth");
  expect_field({{"trimap", {{"erosions", 2.5}}}}, "trimap.erosions");
  expect_field({{"rectify", {{"alpha", 1}}}}, "rectify.alpha");
}

// A pair no wider than the disparity search is refused before the job directory is touched,
// naming the input and the parameters that decide.
TEST_F(StereoStagesTest, APairNarrowerThanTheDisparitySearchIsRefusedBeforeTheJob) {
  inputs.params = {{"disparity", {{"num_disparities", 320}}}};
  auto s = stereo_stages();
  try {
    (void)run_job(inputs, s, tmp / "job", quiet);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.input(), "left");
    EXPECT_NE(e.reason().find("num_disparities"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(tmp / "job"));
  (void)configure_stages(s, {{"disparity", {{"num_disparities", 32}}}});
  EXPECT_NO_THROW(check_image_size(s, size.width, size.height));
  EXPECT_THROW(check_image_size(s, 36, 240), InputError);
}

}  // namespace
}  // namespace easel::pipeline

namespace easel::pipeline {
namespace {

// --- A person's guidance (JobInputs::guidance) through ingest and the trimap stage.

TEST_F(StereoStagesTest, AGuidanceMaskReplacesTheRoughMask) {
  cv::Mat square = cv::Mat::zeros(size, CV_8UC1);
  square(cv::Rect(20, 20, 80, 80)).setTo(255);
  cv::imwrite((tmp / "mask.png").string(), square);
  inputs.guidance.mask = tmp / "mask.png";
  auto s = stereo_stages();
  const auto result = run_job(inputs, s, tmp / "job", quiet);
  ASSERT_TRUE(result.succeeded()) << result.error;
  const auto trimap_stage = to_json(result.manifest)["stages"][4];
  EXPECT_EQ(trimap_stage["metrics"]["rough_mask"], "guidance_mask.png") << trimap_stage.dump();
  EXPECT_EQ(trimap_stage["metrics"]["guidance"], nlohmann::json::array({"mask"}));
  const cv::Mat trimap = JobDirectory(tmp / "job").read_image("trimap.png");
  EXPECT_EQ(trimap.at<std::uint8_t>(60, 60), 255) << "the person's square";
  EXPECT_EQ(trimap.at<std::uint8_t>(120, 170), 0) << "the disc the depth found";
  EXPECT_TRUE(to_json(result.manifest)["inputs"].contains("mask"));
}

TEST_F(StereoStagesTest, ABoxAndScribblesCorrectTheRoughMask) {
  cv::Mat scribbles(size, CV_8UC1, cv::Scalar(128));
  cv::line(scribbles, {150, 120}, {190, 120}, cv::Scalar(0), 5);  // "this is not the object"
  cv::imwrite((tmp / "scribbles.png").string(), scribbles);
  inputs.guidance.scribbles = tmp / "scribbles.png";
  inputs.guidance.box = "100,50,100,140";  // cuts off the disc's right side
  auto s = stereo_stages();
  const auto result = run_job(inputs, s, tmp / "job", quiet);
  ASSERT_TRUE(result.succeeded()) << result.error;
  EXPECT_EQ(to_json(result.manifest)["stages"][4]["metrics"]["guidance"],
            nlohmann::json::array({"box", "scribbles"}));
  const cv::Mat trimap = JobDirectory(tmp / "job").read_image("trimap.png");
  EXPECT_EQ(trimap.at<std::uint8_t>(120, 170), 0) << "under the background scribble";
  EXPECT_EQ(trimap.at<std::uint8_t>(120, 215), 0) << "right of the box";
  EXPECT_EQ(trimap.at<std::uint8_t>(90, 150), 255) << "the disc inside the box";
  EXPECT_EQ(to_json(result.manifest)["inputs"]["box"]["box"],
            nlohmann::json::array({100, 50, 100, 140}));
}

TEST_F(StereoStagesTest, ABoxAloneMakesTheTrimapWhenNoRoughMaskExists) {
  inputs.params["background"] = {{"method", "empty-scene"}};  // skipped: no pair
  inputs.guidance.box = "100,50,140,140";
  auto s = stereo_stages();
  const auto result = run_job(inputs, s, tmp / "job", quiet);
  ASSERT_TRUE(result.succeeded()) << result.error;
  const auto stages = to_json(result.manifest)["stages"];
  EXPECT_EQ(stages[3]["status"], "skipped");
  EXPECT_EQ(stages[4]["status"], "succeeded") << stages[4].dump();
  EXPECT_EQ(stages[4]["metrics"]["rough_mask"], "none");
  const cv::Mat trimap = JobDirectory(tmp / "job").read_image("trimap.png");
  EXPECT_EQ(cv::countNonZero(trimap(cv::Rect(0, 0, 100, 240)) != 0), 0) << "left of the box";
  EXPECT_GT(cv::countNonZero(trimap == 255), 0);
}

TEST_F(StereoStagesTest, GuidanceThatCannotBeUsedIsRefusedBeforeTheJobNamingIt) {
  const auto refused_input = [&](const JobInputs& in) -> std::string {
    auto s = stereo_stages();
    try {
      (void)run_job(in, s, tmp / "refused", quiet);
    } catch (const InputError& e) {
      EXPECT_FALSE(std::filesystem::exists(tmp / "refused")) << e.what();
      return e.input();
    }
    return "accepted";
  };
  JobInputs off = inputs;
  off.guidance.box = "400,10,20,20";
  EXPECT_EQ(refused_input(off), "box");
  JobInputs garbled = inputs;
  garbled.guidance.box = "10,10,20";
  EXPECT_EQ(refused_input(garbled), "box");
  cv::imwrite((tmp / "grey.png").string(), cv::Mat(size, CV_8UC1, cv::Scalar(128)));
  JobInputs no_foreground = inputs;
  no_foreground.guidance.trimap = tmp / "grey.png";
  EXPECT_EQ(refused_input(no_foreground), "trimap");
  JobInputs unmarked = inputs;
  unmarked.guidance.scribbles = tmp / "grey.png";
  EXPECT_EQ(refused_input(unmarked), "scribbles");
  cv::imwrite((tmp / "small.png").string(), cv::Mat(10, 10, CV_8UC1, cv::Scalar(255)));
  JobInputs small = inputs;
  small.guidance.mask = tmp / "small.png";
  EXPECT_EQ(refused_input(small), "mask");
}

TEST(ParseBox, ReadsFourIntegersAndClipsToTheImage) {
  EXPECT_EQ(parse_box("10,20,30,40", 100, 100), cv::Rect(10, 20, 30, 40));
  EXPECT_EQ(parse_box("-10,90,30,40", 100, 100), cv::Rect(0, 90, 20, 10));
  for (const char* bad : {"", "10,20,30", "10,20,30,40,", "a,b,c,d", "10, 20,30,40", "1,1,0,5",
                          "1,1,5,-5", "200,200,5,5", "0,0,100,100", "99999999999,0,1,1"}) {
    try {
      (void)parse_box(bad, 100, 100);
      ADD_FAILURE() << "'" << bad << "' was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.input(), "box") << bad;
    }
  }
}

}  // namespace
}  // namespace easel::pipeline
