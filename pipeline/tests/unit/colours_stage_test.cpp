#include <gtest/gtest.h>

#include "../../src/stages/stages.hpp"
#include "easel/pipeline/errors.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::pipeline {
namespace {

class ColoursStageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    view = cv::Mat(40, 60, CV_8UC3, cv::Scalar(30, 30, 200));
    view(cv::Rect(0, 0, 30, 40)).setTo(cv::Scalar(200, 60, 20));
    view(cv::Rect(10, 10, 10, 10)).setTo(cv::Scalar(240, 240, 240));
    mask = cv::Mat(40, 60, CV_8UC1, cv::Scalar(255));
    mask(cv::Rect(50, 0, 10, 40)).setTo(0);
  }
  nlohmann::json run_stage(const nlohmann::json& params) {
    JobDirectory dir(tmp.path());
    dir.write_image("view.png", view);
    if (!mask.empty()) dir.write_image("mask.png", mask);
    auto stage = stages::make_colours_stage();
    (void)stage->configure(params);
    Observer observer;
    StageContext ctx(dir, observer, "colours");
    stage->run(ctx);
    return dir.read_json("palette.json");
  }
  testing::ScratchDir tmp;
  cv::Mat view, mask;
};

TEST_F(ColoursStageTest, WritesPaletteReducedAndLabelsForTheMaskedObject) {
  const nlohmann::json palette = run_stage({{"k", 4}});
  ASSERT_EQ(palette["colours"].size(), 3U);  // three colours exist inside the mask
  double share = 0;
  for (const auto& c : palette["colours"]) {
    share += c["share"].get<double>();
    EXPECT_EQ(c["lab"].size(), 3U);
    EXPECT_EQ(c["srgb"].size(), 3U);
  }
  EXPECT_NEAR(share, 1.0, 1e-9);
  JobDirectory dir(tmp.path());
  const cv::Mat labels = dir.read_image("labels.png");
  const cv::Mat reduced = dir.read_image("reduced.png");
  ASSERT_EQ(labels.type(), CV_8UC1);
  EXPECT_EQ(labels.at<uchar>(5, 55), 255);  // outside the mask
  EXPECT_LT(labels.at<uchar>(5, 5), 3);
  EXPECT_EQ(reduced.at<cv::Vec3b>(5, 55), cv::Vec3b(255, 255, 255));
  // The white square is its own colour, rendered close to the original.
  const cv::Vec3b w = reduced.at<cv::Vec3b>(15, 15);
  EXPECT_GT(w[0], 230);
  EXPECT_GT(w[2], 230);
}

TEST_F(ColoursStageTest, NamesTheNearestPaintOfEveryColour) {
  const nlohmann::json paints = {{"name", "basic"},
                                 {"paints",
                                  {{{"name", "white"}, {"srgb", {255, 255, 255}}},
                                   {{"name", "red"}, {"srgb", {220, 20, 20}}},
                                   {{"name", "blue"}, {"srgb", {10, 50, 210}}}}}};
  const nlohmann::json palette = run_stage({{"k", 3}, {"paints", paints}});
  ASSERT_EQ(palette["colours"].size(), 3U);
  std::set<std::string> names;
  for (const auto& c : palette["colours"]) {
    names.insert(c["paint"].get<std::string>());
    EXPECT_LT(c["paint_delta_e2000"].get<double>(), 12.0);
  }
  EXPECT_EQ(names, (std::set<std::string>{"white", "red", "blue"}));
  EXPECT_EQ(palette["paint_set"], "basic");
}

TEST_F(ColoursStageTest, AutomaticKStopsAtTheColoursThatExist) {
  mask = cv::Mat();
  const nlohmann::json palette =
      run_stage({{"auto_k", true}, {"target_p99_de2000", 1.0}, {"max_k", 16}});
  EXPECT_EQ(palette["auto_k"]["k"], 3);
  EXPECT_TRUE(palette["auto_k"]["met_target"].get<bool>());
}

TEST_F(ColoursStageTest, RejectsBadParametersNamingTheField) {
  auto field_of = [](const nlohmann::json& params) {
    try {
      (void)stages::make_colours_stage()->configure(params);
    } catch (const ParamError& e) {
      return e.field();
    }
    return std::string("no error");
  };
  EXPECT_EQ(field_of({{"colors", 4}}), "colours.colors");
  EXPECT_EQ(field_of({{"k", 0}}), "colours.k");
  EXPECT_EQ(field_of({{"k", 256}}), "colours.k");
  EXPECT_EQ(field_of({{"method", "octree"}}), "colours.method");
  EXPECT_EQ(field_of({{"space", "hsv"}}), "colours.space");
  EXPECT_EQ(field_of({{"method", "kmeans"}, {"kmeans_passes", 0}}), "colours.kmeans_passes");
  EXPECT_EQ(field_of({{"paints", {{"paints", {{{"name", "a"}, {"rgb", {1, 2, 3}}}}}}}}),
            "colours.paints");
}

TEST_F(ColoursStageTest, FailsClearlyOnAMaskOfTheWrongSize) {
  mask = cv::Mat(10, 10, CV_8UC1, cv::Scalar(255));
  try {
    (void)run_stage(nlohmann::json::object());
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mask is 10x10"), std::string::npos);
  }
}

TEST_F(ColoursStageTest, IsSkippedWithoutAView) {
  JobDirectory dir(tmp.path());
  std::string reason;
  EXPECT_FALSE(stages::make_colours_stage()->applicable(dir, reason));
  EXPECT_NE(reason.find("view.png"), std::string::npos);
}

}  // namespace
}  // namespace easel::pipeline
