// The "segment" stage on a job directory this test fills itself (view.png and trimap.png are
// written by other stages in a real job).

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "easel/pipeline/errors.hpp"
#include "easel/pipeline/job.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::pipeline {
namespace {

std::unique_ptr<Stage> take_segment_stage() {
  StageList all = default_stages();
  for (auto& s : all) {
    if (s->name() == "segment") return std::move(s);
  }
  return nullptr;
}

class SegmentStageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cv::Mat view(90, 120, CV_8UC3, cv::Scalar(190, 180, 60));
    cv::circle(view, {60, 45}, 25, cv::Scalar(40, 50, 200), cv::FILLED);
    cv::Mat trimap(90, 120, CV_8UC1, cv::Scalar(0));
    cv::circle(trimap, {60, 45}, 33, cv::Scalar(128), cv::FILLED);
    cv::circle(trimap, {60, 45}, 17, cv::Scalar(255), cv::FILLED);
    dir.write_image("view.png", view);
    dir.write_image("trimap.png", trimap);
    stage = take_segment_stage();
    ASSERT_NE(stage, nullptr);
  }
  testing::ScratchDir tmp;
  JobDirectory dir{tmp.path() / "job"};
  Observer quiet;
  std::unique_ptr<Stage> stage;
};

TEST_F(SegmentStageTest, WritesMaskAlphaAndStates) {
  (void)stage->configure(nullptr);
  std::string reason;
  ASSERT_TRUE(stage->applicable(dir, reason)) << reason;
  StageContext ctx(dir, quiet, "segment");
  stage->run(ctx);
  EXPECT_EQ(ctx.written(), (std::vector<std::string>{"mask.png", "alpha.png", "state.png"}));
  const cv::Mat mask = dir.read_image("mask.png");
  ASSERT_EQ(mask.type(), CV_8UC1);
  EXPECT_EQ(mask.at<std::uint8_t>(45, 60 + 22), 255);  // inside the disc, in the unknown band
  EXPECT_EQ(mask.at<std::uint8_t>(45, 60 + 29), 0);    // outside it, in the band
  EXPECT_EQ(dir.read_image("state.png").type(), CV_8UC3);
  EXPECT_EQ(ctx.metrics_value().at("mode"), "normal");
}

TEST_F(SegmentStageTest, MattingModeWritesSoftAlpha) {
  (void)stage->configure(nlohmann::json{{"mode", "matting"}});
  StageContext ctx(dir, quiet, "segment");
  stage->run(ctx);
  EXPECT_EQ(dir.read_image("alpha.png").type(), CV_8UC1);
  EXPECT_EQ(ctx.metrics_value().at("mode"), "matting");
}

TEST_F(SegmentStageTest, BadParametersAreRefusedByName) {
  try {
    (void)stage->configure(nlohmann::json{{"edge_gate", -0.5}});
    FAIL() << "expected ParamError";
  } catch (const ParamError& e) {
    EXPECT_EQ(e.field(), "segment.edge_gate");
  }
  EXPECT_THROW((void)stage->configure(nlohmann::json{{"mode", "fast"}}), ParamError);
  EXPECT_THROW((void)stage->configure(nlohmann::json{{"edge_gates", 0.5}}), ParamError);
  EXPECT_THROW((void)stage->configure(nlohmann::json{{"histogram_bins", 2.5}}), ParamError);
  EXPECT_THROW((void)stage->configure(nlohmann::json{{"matting_band", "fixed"}}), ParamError);
  try {
    (void)stage->configure(nlohmann::json{{"matting_mixing_ratio", 0.0}});
    FAIL() << "expected ParamError";
  } catch (const ParamError& e) {
    EXPECT_EQ(e.field(), "segment.matting_mixing_ratio");
  }
  // Both bands are accepted and resolved.
  const auto resolved = stage->configure(nlohmann::json{
      {"mode", "matting"}, {"matting_band", "stop_states"}, {"matting_probe_radius", 4}});
  EXPECT_EQ(resolved.at("matting_band"), "stop_states");
  EXPECT_EQ(resolved.at("matting_probe_radius"), 4);
}

TEST_F(SegmentStageTest, SkipsWithoutATrimapAndFailsOnABadOne) {
  (void)stage->configure(nullptr);
  testing::ScratchDir other;
  JobDirectory empty{other.path()};
  empty.write_image("view.png", dir.read_image("view.png"));
  std::string reason;
  EXPECT_FALSE(stage->applicable(empty, reason));
  EXPECT_NE(reason.find("trimap.png"), std::string::npos);
  dir.write_image("trimap.png", cv::Mat(90, 120, CV_8UC1, cv::Scalar(128)));
  StageContext ctx(dir, quiet, "segment");
  try {
    stage->run(ctx);
    FAIL() << "expected StageError";
  } catch (const StageError& e) {
    EXPECT_NE(std::string(e.what()).find("no sure-foreground"), std::string::npos);
  }
}

}  // namespace
}  // namespace easel::pipeline
