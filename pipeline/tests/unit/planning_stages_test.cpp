// The orientation, plan and paint stages on a job directory built here (mask, labels, palette as
// the segment and colour stages would write them).

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "easel/pipeline/errors.hpp"
#include "easel/pipeline/job.hpp"
#include "easel/planning/strokes_io.hpp"
#include "easel/planning/trajectory.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::pipeline {
namespace {

std::unique_ptr<Stage> take(const std::string& name) {
  auto list = default_stages();
  for (auto& s : list) {
    if (s->name() == name) return std::move(s);
  }
  return nullptr;
}

void write_target(JobDirectory& dir, int colours_in_palette = 3) {
  cv::Mat mask(120, 160, CV_8UC1, cv::Scalar(0));
  cv::ellipse(mask, {80, 60}, {60, 40}, 0, 0, 360, cv::Scalar(255), cv::FILLED);
  cv::Mat labels(mask.size(), CV_8UC1, cv::Scalar(255));
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      if (mask.at<unsigned char>(y, x) != 0)
        labels.at<unsigned char>(y, x) = x < 60 ? 0 : x < 100 ? 1 : 2;
    }
  }
  dir.write_image("mask.png", mask);
  dir.write_image("labels.png", labels);
  nlohmann::json colours = nlohmann::json::array();
  const int rgb[3][3] = {{230, 210, 160}, {190, 60, 50}, {40, 40, 90}};
  for (int i = 0; i < colours_in_palette; ++i) {
    const auto lab = perception::srgb_to_lab(cv::Vec3b(rgb[i][0], rgb[i][1], rgb[i][2]));
    colours.push_back({{"srgb", {rgb[i][0], rgb[i][1], rgb[i][2]}},
                       {"lab", {lab.L, lab.a, lab.b}},
                       {"share", 0.3}});  // a field this reader does not need
  }
  dir.write_json("palette.json", {{"colours", colours}, {"method", "test"}});
}

struct Quiet final : Observer {};

void run_stage(const std::string& name, JobDirectory& dir, const nlohmann::json& params,
               nlohmann::json* metrics = nullptr) {
  auto stage = take(name);
  ASSERT_NE(stage, nullptr) << name;
  (void)stage->configure(params);
  std::string reason;
  ASSERT_TRUE(stage->applicable(dir, reason)) << reason;
  Quiet quiet;
  StageContext ctx(dir, quiet, name);
  stage->run(ctx);
  if (metrics != nullptr) *metrics = ctx.metrics_value();
}

TEST(PlanningStages, OrientationPlanAndPaintWriteTheirArtifacts) {
  easel::testing::ScratchDir scratch;
  JobDirectory dir(scratch.path());
  write_target(dir);
  run_stage("orientation", dir, nullptr);
  const cv::Mat orientation = dir.read_image("orientation.png");
  EXPECT_EQ(orientation.size(), cv::Size(160, 120));

  nlohmann::json plan_metrics;
  run_stage(
      "plan", dir,
      {{"canvas_width_mm", 200.0}, {"canvas_height_mm", 150.0}, {"radii_mm", {8.0, 4.0, 2.0}}},
      &plan_metrics);
  const auto parsed = planning::strokes_from_json(dir.read_json("strokes.json"));
  EXPECT_GT(parsed.schedule.strokes.size(), 10U);
  EXPECT_EQ(parsed.schedule.washes, 2);
  EXPECT_LT(plan_metrics["travel_mm"].get<double>(),
            plan_metrics["travel_unordered_mm"].get<double>());
  const auto trajectory = dir.read_json("trajectory.json").get<planning::Trajectory>();
  EXPECT_EQ(trajectory.stroke_count(), static_cast<int>(parsed.schedule.strokes.size()));
  EXPECT_NE(dir.read_text("strokes.svg").find("<g id=\"colour-2\""), std::string::npos);

  nlohmann::json paint_metrics;
  run_stage("paint", dir, {{"rounds", 2}}, &paint_metrics);
  const auto rounds = paint_metrics["rounds"];
  ASSERT_GE(rounds.size(), 2U);
  EXPECT_GE(rounds.back()["score"]["covered_percent"].get<double>(), 99.0);
  EXPECT_LE(rounds.back()["score"]["mean_delta_e76"].get<double>(),
            rounds.front()["score"]["mean_delta_e76"].get<double>());
  EXPECT_EQ(dir.read_image("canvas.png").size(), cv::Size(160, 120));
  EXPECT_TRUE(dir.has("canvas_round_0.png"));
  EXPECT_TRUE(dir.has("feedback_strokes.json"));
}

TEST(PlanningStages, RejectBadParametersUpFront) {
  auto plan = take("plan");
  ASSERT_NE(plan, nullptr);
  EXPECT_THROW((void)plan->configure({{"k_region", 3.5}}), ParamError);
  EXPECT_THROW((void)plan->configure({{"k_region", 0.0}}), ParamError);
  EXPECT_THROW((void)plan->configure({{"canvas_width_mm", 50.0}, {"radii_mm", {30.0}}}),
               ParamError);
  EXPECT_THROW((void)plan->configure({{"colour_order", "rainbow"}}), ParamError);
  EXPECT_THROW((void)plan->configure({{"k_regoin", 0.5}}), ParamError);
  auto paint = take("paint");
  EXPECT_THROW((void)paint->configure({{"feedback_radii_mm", {1.0, 2.0}}}), ParamError);
}

TEST(PlanningStages, RefuseAPaletteThatDoesNotMatchTheLabels) {
  easel::testing::ScratchDir scratch;
  JobDirectory dir(scratch.path());
  write_target(dir, 2);  // labels use index 2, the palette has two colours
  auto stage = take("plan");
  (void)stage->configure(nullptr);
  Quiet quiet;
  StageContext ctx(dir, quiet, "plan");
  try {
    stage->run(ctx);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mismatch"), std::string::npos) << e.what();
  }
}

TEST(PlanningStages, RefuseAnEmptyMask) {
  easel::testing::ScratchDir scratch;
  JobDirectory dir(scratch.path());
  write_target(dir);
  dir.write_image("mask.png", cv::Mat(120, 160, CV_8UC1, cv::Scalar(0)));
  for (const char* name : {"orientation", "plan"}) {
    auto stage = take(name);
    (void)stage->configure(nullptr);
    Quiet quiet;
    StageContext ctx(dir, quiet, name);
    EXPECT_THROW(stage->run(ctx), std::invalid_argument) << name;
  }
}

TEST(PlanningStages, AreSkippedWithoutTheirInputs) {
  easel::testing::ScratchDir scratch;
  JobDirectory dir(scratch.path());
  std::string reason;
  EXPECT_FALSE(take("plan")->applicable(dir, reason));
  EXPECT_NE(reason.find("mask.png"), std::string::npos);
}

}  // namespace
}  // namespace easel::pipeline
