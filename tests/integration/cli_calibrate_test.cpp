// `easel calibrate` end to end: from chessboard files, and from a stereo head (directory cameras
// standing in for the devices) with the guided capture.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "cli_support.hpp"
#include "easel/perception/stereo_calibration.hpp"
#include "easel/testing/chessboard_rig.hpp"

namespace easel {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::cli::run_cli;
namespace board = testing::chessboard;

// Writes left/NN.png and right/NN.png for each pair.
void write_pairs(const fs::path& dir, const std::vector<cv::Mat>& lefts,
                 const std::vector<cv::Mat>& rights) {
  fs::create_directories(dir / "left");
  fs::create_directories(dir / "right");
  for (std::size_t i = 0; i < lefts.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%02zu.png", i);
    ASSERT_TRUE(cv::imwrite((dir / "left" / name).string(), lefts[i]));
    ASSERT_TRUE(cv::imwrite((dir / "right" / name).string(), rights[i]));
  }
}

std::size_t files_in(const fs::path& dir) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), {}));
}

TEST(CliCalibrate, GuidedCaptureKeepsDistinctBoardPairsAndCalibrates) {
  testing::ScratchDir scratch("easel-cli-calibrate");
  const board::Rig rig;
  std::vector<cv::Mat> lefts, rights;
  board::render_pairs(rig, 7, lefts, rights);
  // A frame without the board, and a frame where the board did not move: neither is kept.
  lefts.insert(lefts.begin() + 2, cv::Mat(rig.size, CV_8UC3, cv::Scalar::all(90)));
  rights.insert(rights.begin() + 2, cv::Mat(rig.size, CV_8UC3, cv::Scalar::all(90)));
  lefts.insert(lefts.begin() + 4, lefts[3].clone());
  rights.insert(rights.begin() + 4, rights[3].clone());
  write_pairs(scratch.path(), lefts, rights);

  const fs::path out = scratch / "stereo.yml";
  const fs::path saved = scratch / "kept";
  const auto r =
      run_cli("calibrate --board 9x6 --square 0.025 --stereo dir:" + (scratch / "left").string() +
              "+dir:" + (scratch / "right").string() +
              " --pairs 7 --interval-ms 0 --min-motion 0.01 --save " + saved.string() + " --out " +
              out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("pair 1/7 kept (frame 1)"));
  // Frames 3 (no board) and 5 (no motion) are passed over, so the 7th pair is frame 9.
  EXPECT_THAT(r.output, HasSubstr("pair 7/7 kept (frame 9)"));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("(frame 3)")));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("(frame 5)")));
  EXPECT_THAT(r.output, HasSubstr("board coverage: left "));
  EXPECT_EQ(files_in(saved), 14u);
  const auto c = perception::read_stereo_calibration(out);
  EXPECT_NEAR(c.M1.at<double>(0, 0), rig.focal, 0.01 * rig.focal);
  EXPECT_NEAR(c.baseline(), rig.baseline, 0.01 * rig.baseline);
}

TEST(CliCalibrate, TooFewBoardPairsFromTheHeadIsAnError) {
  testing::ScratchDir scratch("easel-cli-calibrate");
  std::vector<cv::Mat> lefts, rights;
  board::render_pairs(board::Rig{}, 2, lefts, rights);
  write_pairs(scratch.path(), lefts, rights);
  const auto r = run_cli("calibrate --stereo dir:" + (scratch / "left").string() +
                         "+dir:" + (scratch / "right").string() +
                         " --pairs 5 --interval-ms 0 --min-motion 0.01 --out " +
                         (scratch / "stereo.yml").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("kept 2 of 5 pairs after 2 frames"));
  EXPECT_THAT(r.output, HasSubstr("no more images"));
  EXPECT_THAT(r.output, HasSubstr("too few board pairs"));
  EXPECT_FALSE(fs::exists(scratch / "stereo.yml"));
}

TEST(CliCalibrate, AnAbsentCameraIsNamedAndNothingIsWritten) {
  testing::ScratchDir scratch("easel-cli-calibrate");
  const auto r = run_cli("calibrate --stereo v4l2:/dev/video97+v4l2:/dev/video98 --out " +
                         (scratch / "stereo.yml").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("/dev/video9"));
  EXPECT_THAT(r.output, HasSubstr("no such device"));
  EXPECT_FALSE(fs::exists(scratch / "stereo.yml"));
}

TEST(CliCalibrate, FilesAndTheHeadAreExclusiveAndOneIsRequired) {
  const auto both =
      run_cli("calibrate --left 'a*.png' --right 'b*.png' --stereo dir:x+dir:y --out s.yml");
  EXPECT_NE(both.exit_code, 0);
  EXPECT_THAT(both.output, HasSubstr("excludes"));
  const auto none = run_cli("calibrate --out s.yml");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_THAT(none.output, HasSubstr("--left and --right (or --stereo) are required"));
}

// Lefts 0..7 with rights 1..8 (a folder listing off by one): refused, nothing written, unless
// --force; every refusal exits 2, a bad option value included, with a message a person can read.
TEST(CliCalibrate, AnImplausibleCalibrationIsNotWrittenWithoutForce) {
  testing::ScratchDir scratch("easel-cli-calibrate-implausible");
  const board::Rig rig;
  std::vector<cv::Mat> lefts, rights;
  board::render_pairs(rig, 9, lefts, rights);
  lefts.pop_back();
  rights.erase(rights.begin());
  write_pairs(scratch.path(), lefts, rights);
  const fs::path out = scratch / "stereo.yml";
  const std::string args = "calibrate --board 9x6 --square 0.025 --left '" +
                           (scratch / "left").string() + "/*.png' --right '" +
                           (scratch / "right").string() + "/*.png' --out " + out.string();
  const auto refused = run_cli(args);
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_THAT(refused.output, HasSubstr("the RMS reprojection error is"));
  EXPECT_THAT(refused.output, HasSubstr("nothing written"));
  EXPECT_FALSE(fs::exists(out));

  const auto forced = run_cli(args + " --force");
  EXPECT_EQ(forced.exit_code, 0) << forced.output;
  EXPECT_TRUE(fs::exists(out));

  const auto zero = run_cli("calibrate --square 0 --left a --right b --out " + out.string());
  EXPECT_EQ(zero.exit_code, 2) << zero.output;
  EXPECT_THAT(zero.output, HasSubstr("must be a number > 0, not '0'"));
  EXPECT_LT(zero.output.size(), 400U) << zero.output;
}

TEST(CliCapture, WritesTheStereoPairAndTheEmptyScenePair) {
  testing::ScratchDir scratch("easel-cli-capture");
  std::vector<cv::Mat> lefts, rights;
  board::render_pairs(board::Rig{}, 1, lefts, rights);
  write_pairs(scratch.path(), lefts, rights);
  const std::string head =
      "dir:" + (scratch / "left").string() + "+dir:" + (scratch / "right").string();
  const fs::path out = scratch / "scene";
  const auto scene = run_cli("capture --stereo " + head + " --out " + out.string());
  ASSERT_EQ(scene.exit_code, 0) << scene.output;
  EXPECT_THAT(scene.output, HasSubstr("captured 640x480"));
  const cv::Mat left = cv::imread((out / "left.png").string());
  ASSERT_FALSE(left.empty());
  EXPECT_EQ(cv::norm(left, lefts[0], cv::NORM_INF), 0.0);
  const auto background =
      run_cli("capture --stereo " + head + " --background --out " + out.string());
  ASSERT_EQ(background.exit_code, 0) << background.output;
  EXPECT_TRUE(fs::exists(out / "background_left.png"));
  EXPECT_TRUE(fs::exists(out / "background_right.png"));
}

TEST(CliCapture, AnAbsentDeviceWritesNothing) {
  testing::ScratchDir scratch("easel-cli-capture");
  const auto r =
      run_cli("capture --stereo sbs:v4l2:/dev/video96 --out " + (scratch / "scene").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("easel capture: camera v4l2:/dev/video96: no such device"));
  EXPECT_FALSE(fs::exists(scratch / "scene"));
}

}  // namespace
}  // namespace easel
