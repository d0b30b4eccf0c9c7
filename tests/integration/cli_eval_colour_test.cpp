// `easel eval colour` end to end on a folder of images the test makes: the tables and the JSON,
// the peers in the same run, and bad arguments named.

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>

#include "cli_support.hpp"
#include "easel/testing/test_support.hpp"

namespace {

using easel::testing::cli::Outcome;
using easel::testing::cli::run_cli;

// A photograph-like picture: smooth shading, a few objects, noise, a small rare patch.
cv::Mat picture(unsigned seed, cv::Size size) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> any(0, 255);
  cv::Mat img(size, CV_8UC3);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      img.at<cv::Vec3b>(y, x) = {static_cast<uchar>(60 + 120 * y / img.rows),
                                 static_cast<uchar>(90 + 100 * x / img.cols),
                                 static_cast<uchar>(150 - 60 * y / img.rows)};
    }
  }
  for (int i = 0; i < 6; ++i) {
    cv::circle(img, {any(rng) * img.cols / 256, any(rng) * img.rows / 256}, 20 + any(rng) / 3,
               cv::Scalar(any(rng), any(rng), any(rng)), cv::FILLED);
  }
  cv::rectangle(img, {10, 10, 12, 12}, cv::Scalar(0, 0, 255), cv::FILLED);
  cv::Mat noise(img.size(), CV_8UC3);
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(3));
  cv::add(img, noise, img);
  cv::GaussianBlur(img, img, cv::Size(3, 3), 0.8);
  return img;
}

TEST(CliEvalColour, RunsOursAndThePeersOnAFolderAndWritesTheFigures) {
  const easel::testing::ScratchDir tmp;
  const auto dir = tmp / "images";
  std::filesystem::create_directories(dir);
  cv::imwrite((dir / "a.png").string(), picture(1, {640, 480}));
  cv::imwrite((dir / "b.png").string(), picture(2, {480, 640}));      // portrait: rotated
  cv::imwrite((dir / "c.jpg").string(), picture(3, {700, 500}));      // larger: centre-cropped
  cv::imwrite((dir / "small.png").string(), picture(4, {320, 240}));  // skipped without --upscale
  const auto json = tmp / "colour.json";
  const Outcome o = run_cli("eval colour --images " + dir.string() +
                            " --k 4,16 --space rgb,lab --repeat 1 --methods "
                            "sub-mdc+k,sub-mdc+k-paper,quality,wu,kmeans++ --json " +
                            json.string());
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("skipping small.png"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("Table 2 layout"), std::string::npos) << o.output;
  std::ifstream in(json);
  const auto figures = nlohmann::json::parse(in);
  EXPECT_EQ(figures["images"].size(), 3U);
  std::set<std::string> seen;
  for (const auto& row : figures["summary"]) {
    const std::string name = row["method"].get<std::string>() + "/" +
                             row["space"].get<std::string>() + "/" +
                             std::to_string(row["k"].get<int>());
    seen.insert(name);
    EXPECT_GT(row["mse_lab"].get<double>(), 0.0) << name;
    EXPECT_LE(row["colours"].get<int>(), row["k"].get<int>()) << name;
    EXPECT_GE(row["max_de76"].get<double>(), row["p99_de76"].get<double>()) << name;
    EXPECT_GT(row["ms"].get<double>(), 0.0) << name;
  }
  for (const char* expected : {"sub-mdc+k/lab/16", "sub-mdc+k/rgb/4", "sub-mdc+k-paper/lab/16",
                               "quality/lab/16", "wu/rgb/16", "kmeans++/lab/16"}) {
    EXPECT_EQ(seen.count(expected), 1U) << expected;
  }
  EXPECT_EQ(seen.count("wu/lab/16"), 0U);  // an RGB-only peer
  // More colours, less error, for the library default.
  auto mse = [&](const std::string& method, const std::string& space, int k) {
    for (const auto& row : figures["summary"]) {
      if (row["method"] == method && row["space"] == space && row["k"] == k)
        return row["mse_lab"].get<double>();
    }
    return -1.0;
  };
  EXPECT_LT(mse("sub-mdc+k", "lab", 16), mse("sub-mdc+k", "lab", 4));
  const auto& acceptance = figures["acceptance"];
  EXPECT_GT(acceptance["time_ratio_vs_wu"].get<double>(), 0.0);
  EXPECT_GT(acceptance["sub_mdc_lab_16"]["p99_de2000"].get<double>(), 0.0);
}

TEST(CliEvalColour, BadArgumentsAreNamed) {
  const easel::testing::ScratchDir tmp;
  const auto empty = tmp / "empty";
  std::filesystem::create_directories(empty);
  Outcome o = run_cli("eval colour --images " + empty.string());
  EXPECT_NE(o.exit_code, 0);
  EXPECT_NE(o.output.find("--images"), std::string::npos) << o.output;
  cv::imwrite((empty / "a.png").string(), picture(5, {640, 480}));
  o = run_cli("eval colour --images " + empty.string() + " --k 0");
  EXPECT_NE(o.exit_code, 0);
  EXPECT_NE(o.output.find("--k"), std::string::npos) << o.output;
  o = run_cli("eval colour --images " + empty.string() + " --methods octree");
  EXPECT_NE(o.exit_code, 0);
  EXPECT_NE(o.output.find("octree"), std::string::npos) << o.output;
}

}  // namespace
