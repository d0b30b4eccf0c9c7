#include "easel/perception/stereo_calibration.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "easel/testing/chessboard_rig.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::perception {
namespace {

using testing::chessboard::kCorners;
using testing::chessboard::kSquare;
using testing::chessboard::render_pairs;
using testing::chessboard::Rig;

TEST(BoardCoverage, NamesTheCellsNoViewReached) {
  const cv::Size image(300, 300);
  // One view in the top-left cell, one spanning the two bottom-right cells.
  const std::vector<std::vector<cv::Point2f>> views = {{{10, 10}, {90, 90}},
                                                       {{150, 250}, {290, 290}, {295, 280}}};
  const BoardCoverage coverage = board_coverage(views, image);
  EXPECT_EQ(coverage.views_per_cell, (std::vector<int>{1, 0, 0, 0, 0, 0, 0, 1, 1}));
  EXPECT_NEAR(coverage.covered_fraction(), 3.0 / 9.0, 1e-12);
  EXPECT_EQ(coverage.missing(), (std::vector<std::string>{"top", "top-right", "left", "centre",
                                                          "right", "bottom-left"}));
  // A corner on the far edge counts in the last cell, not outside the grid.
  const BoardCoverage edge = board_coverage({{{300, 300}}}, image, {2, 2});
  EXPECT_EQ(edge.views_per_cell, (std::vector<int>{0, 0, 0, 1}));
  EXPECT_EQ(edge.missing().front(), "row 1, column 1");
  EXPECT_THROW((void)board_coverage(views, image, {0, 3}), std::invalid_argument);
}

TEST(StereoCalibration, FindsTheBoardOrSaysItIsNotThere) {
  const Rig rig;
  std::vector<cv::Mat> lefts, rights;
  render_pairs(rig, 1, lefts, rights);
  EXPECT_EQ(find_chessboard(lefts[0], kCorners).size(), static_cast<std::size_t>(kCorners.area()));
  EXPECT_TRUE(find_chessboard(cv::Mat(rig.size, CV_8UC3, cv::Scalar::all(90)), kCorners).empty());
}

TEST(StereoCalibration, RecoversFocalLengthAndBaselineFromRenderedBoards) {
  const Rig rig;
  std::vector<cv::Mat> lefts, rights;
  render_pairs(rig, 10, lefts, rights);
  lefts.push_back(cv::Mat(rig.size, CV_8UC3, cv::Scalar::all(90)));  // no board: must be rejected
  rights.push_back(cv::Mat(rig.size, CV_8UC3, cv::Scalar::all(90)));
  ChessboardOptions options;
  options.square_size = kSquare;
  const auto report = calibrate_stereo_from_chessboards(lefts, rights, options);
  EXPECT_EQ(report.used_pairs.size(), 10U);
  ASSERT_EQ(report.rejected_pairs, std::vector<int>{10});
  const auto& c = report.calibration;
  EXPECT_NEAR(c.M1.at<double>(0, 0), rig.focal, 0.01 * rig.focal);
  EXPECT_NEAR(c.M1.at<double>(1, 1), rig.focal, 0.01 * rig.focal);
  EXPECT_NEAR(c.M2.at<double>(0, 0), rig.focal, 0.01 * rig.focal);
  EXPECT_NEAR(c.baseline(), rig.baseline, 0.01 * rig.baseline);
  EXPECT_NEAR(c.T.at<double>(0), rig.T()[0], 0.01 * rig.baseline);
  std::printf(
      "calibration: focal %.3f px (true %.1f, %.3f %%), baseline %.5f (true %.3f, %.3f %%), "
      "RMS %.3f px, rectified epipolar %.3f px\n",
      c.M1.at<double>(0, 0), rig.focal, 100 * (c.M1.at<double>(0, 0) / rig.focal - 1), c.baseline(),
      rig.baseline, 100 * (c.baseline() / rig.baseline - 1), report.rms_reprojection_error,
      report.rectified_epipolar_error);
  EXPECT_LT(report.rms_reprojection_error, 0.3);
  EXPECT_LT(report.rectified_epipolar_error, 0.3);
  EXPECT_EQ(c.image_size, rig.size);
  EXPECT_EQ(c.Q.rows, 4);
  // Coverage counts used views only, so no cell can hold more than the 10 boards.
  ASSERT_EQ(report.left_coverage.views_per_cell.size(), 9U);
  for (const int n : report.left_coverage.views_per_cell)
    EXPECT_LE(n, 10);
  EXPECT_GT(report.left_coverage.covered_fraction(), 0.0);

  // The saved file reads back to the same numbers.
  const auto back = parse_stereo_calibration(format_stereo_calibration(c));
  EXPECT_EQ(back.image_size, c.image_size);
  EXPECT_LT(cv::norm(back.M1, c.M1, cv::NORM_INF), 1e-9);
  EXPECT_LT(cv::norm(back.Q, c.Q, cv::NORM_INF), 1e-9);
  EXPECT_LT(cv::norm(back.T, c.T, cv::NORM_INF), 1e-12);

  // Rectifying a rendered pair puts the corners of both views on the same rows.
  const auto maps = make_rectification_maps(c);
  const auto rectified = rectify_pair(lefts[0], rights[0], maps);
  std::vector<cv::Point2f> l, r;
  ASSERT_TRUE(cv::findChessboardCorners(rectified.left, kCorners, l));
  ASSERT_TRUE(cv::findChessboardCorners(rectified.right, kCorners, r));
  double worst = 0;
  for (std::size_t i = 0; i < l.size(); ++i)
    worst = std::max(worst, std::abs(double(l[i].y - r[i].y)));
  EXPECT_LT(worst, 1.5);
}

TEST(StereoCalibration, TooFewBoardsIsAnErrorListingTheRejectedPairs) {
  const std::vector<cv::Mat> blank(4, cv::Mat(120, 160, CV_8UC3, cv::Scalar::all(90)));
  try {
    (void)calibrate_stereo_from_chessboards(blank, blank, {});
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rejected pairs: 0, 1, 2, 3"), std::string::npos);
  }
  EXPECT_THROW((void)calibrate_stereo_from_chessboards(blank, {blank[0]}, {}),
               std::invalid_argument);
  ChessboardOptions bad;
  bad.square_size = 0;
  EXPECT_THROW((void)calibrate_stereo_from_chessboards(blank, blank, bad), std::invalid_argument);
}

// The lefts of pairs 0..8 with the rights of pairs 1..9: every right view shows the board where
// another moment put it. A calibration still comes out, far off (no camera model fits), and must
// be called implausible rather than written.
TEST(StereoCalibration, PairsMisalignedByOneAreImplausible) {
  const Rig rig;
  std::vector<cv::Mat> lefts, rights;
  render_pairs(rig, 10, lefts, rights);
  lefts.pop_back();
  rights.erase(rights.begin());
  ChessboardOptions options;
  options.square_size = kSquare;
  const auto report = calibrate_stereo_from_chessboards(lefts, rights, options);
  const auto problems = calibration_problems(report);
  std::printf(
      "misaligned by one: RMS %.1f px, epipolar %.1f px, focal %.0f px, %zu pairs disagreeing, "
      "%zu dropped\n",
      report.rms_reprojection_error, report.rectified_epipolar_error,
      report.calibration.M1.at<double>(0, 0), report.disagreeing_pairs.size(),
      report.dropped_pairs.size());
  ASSERT_FALSE(problems.empty());
  EXPECT_NE(problems.front().find("RMS reprojection error"), std::string::npos) << problems.front();
  EXPECT_EQ(report.pair_errors.size(), report.used_pairs.size());

  // The aligned pairs pass every bound.
  const auto good = calibrate_stereo_from_chessboards(
      std::vector<cv::Mat>(lefts.begin(), lefts.end()),
      [&] {
        std::vector<cv::Mat> l, r;
        render_pairs(rig, 9, l, r);
        return r;
      }(),
      options);
  EXPECT_TRUE(calibration_problems(good).empty());
  EXPECT_TRUE(good.dropped_pairs.empty());
}

// Two right views swapped among ten pairs (each shows the board at another pair's moment): their
// rig poses disagree with the others', they are named and left out, and the rest calibrate as if
// they had not been there.
TEST(StereoCalibration, PairsWhoseViewsWereNotTakenTogetherAreLeftOut) {
  const Rig rig;
  std::vector<cv::Mat> lefts, rights;
  render_pairs(rig, 10, lefts, rights);
  std::swap(rights[3], rights[7]);
  ChessboardOptions options;
  options.square_size = kSquare;
  const auto report = calibrate_stereo_from_chessboards(lefts, rights, options);
  EXPECT_EQ(report.dropped_pairs, (std::vector<int>{3, 7}));
  EXPECT_EQ(report.used_pairs, (std::vector<int>{0, 1, 2, 4, 5, 6, 8, 9}));
  EXPECT_LT(report.rms_reprojection_error, 0.5);
  EXPECT_NEAR(report.calibration.M1.at<double>(0, 0), rig.focal, 0.02 * rig.focal);
  EXPECT_TRUE(calibration_problems(report).empty());
}

std::string minimal_yaml(bool with_size, bool with_t) {
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  if (with_size) fs << "image_size" << std::vector<int>{320, 240};
  const cv::Mat K = (cv::Mat_<double>(3, 3) << 300, 0, 160, 0, 300, 120, 0, 0, 1);
  fs << "M1" << K << "D1" << cv::Mat::zeros(1, 5, CV_64F) << "M2" << K << "D2"
     << cv::Mat::zeros(1, 5, CV_64F) << "R" << cv::Mat::eye(3, 3, CV_64F);
  if (with_t) fs << "T" << (cv::Mat_<double>(3, 1) << -0.1, 0, 0);
  return fs.releaseAndGetString();
}

TEST(StereoCalibration, MissingRectificationIsComputedAndMissingFieldsAreNamed) {
  const auto c = parse_stereo_calibration(minimal_yaml(true, true));
  EXPECT_EQ(c.image_size, cv::Size(320, 240));
  ASSERT_EQ(c.Q.rows, 4);
  EXPECT_NEAR(c.rectified_focal_length(), 300.0, 1e-3);
  EXPECT_NEAR(c.baseline(), 0.1, 1e-12);
  auto message = [](const std::string& text) {
    try {
      (void)parse_stereo_calibration(text);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(minimal_yaml(true, false)).find("'T' is missing"), std::string::npos);
  EXPECT_NE(message(minimal_yaml(false, true)).find("image size is missing"), std::string::npos);
  EXPECT_NE(message("not: [a, calibration").find("calibration"), std::string::npos);
  try {
    require_image_size(c, {640, 480}, "left");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "left: size 640x480 differs from the calibration's image size 320x240"),
              std::string::npos);
  }
  const auto maps = make_rectification_maps(c);
  const cv::Mat wrong(480, 640, CV_8UC3, cv::Scalar::all(0));
  EXPECT_THROW((void)rectify_pair(wrong, wrong, maps), std::invalid_argument);
}

// Found by fuzz/calibration_fuzz.cpp: both escaped as cv::Exception instead of naming the problem.
TEST(StereoCalibration, MisshapenInputIsAnInvalidArgument) {
  auto message = [](const std::string& text) {
    try {
      (void)parse_stereo_calibration(text);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("%YAML:1.0\n---\n- 1\n- 2\n").find("top level"), std::string::npos);
  std::string four = minimal_yaml(true, true);
  const auto t = four.find("T:");
  ASSERT_NE(t, std::string::npos);
  four = four.substr(0, t) +
         "T: !!opencv-matrix\n   rows: 1\n   cols: 4\n   dt: d\n   data: [ 0.1, 0., 0., 1. ]\n";
  EXPECT_NE(message(four).find("'T' must have 3 elements"), std::string::npos) << message(four);
}

// Found by fuzz/calibration_fuzz.cpp: OpenCV's own FileStorage parsers hang (a stray '-' where the
// YAML reader expects a second document) or overflow the stack (deep nesting) on these; they are
// refused before OpenCV sees them.
TEST(StereoCalibration, TextOpenCVCannotParseSafelyIsRefusedFirst) {
  auto message = [](const std::string& text) {
    try {
      (void)parse_stereo_calibration(text);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("%YAML:1.\n---%:1\n.L--\ni").find("text after '---' at line 2"),
            std::string::npos);
  EXPECT_NE(message("%YAML:1.0\na: 1\n...\n-x\n").find("'...' at line 3"), std::string::npos);
  EXPECT_NE(message("%YAML:1.0\n---\nM1: 1\n---\n-x\n").find("only one YAML document"),
            std::string::npos);
  EXPECT_NE(message("%YAML:1.0\n   a: 1\n  xy--\n").find("column 0 (line 2)"), std::string::npos);
  EXPECT_NE(message("%YAML:1.0\n---\nM1: " + std::string(200000, '[') + "\n").find("nested"),
            std::string::npos);
  std::string xml = "<?xml version=\"1.0\"?>\n<opencv_storage>\n";
  for (int i = 0; i < 50000; ++i)
    xml += "<a>";
  EXPECT_NE(message(xml).find("nested deeper than 16 levels (line 3)"), std::string::npos);
  EXPECT_NE(message(std::string("%YAML:1.0\nimage_width: 3\0", 25)).find("control character 0"),
            std::string::npos);
  EXPECT_NE(message("%YAML:1.0\na: 1\rb: 2\n").find("carriage return"), std::string::npos);
  EXPECT_NE(message(std::string(2U << 20, ' ')).find("larger than"), std::string::npos);
  // What OpenCV writes, with CRLF line ends, a comment and a BOM, still parses.
  std::string crlf;
  for (const char c : "\xEF\xBB\xBF" + minimal_yaml(true, true) + "# end\n") {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  EXPECT_EQ(parse_stereo_calibration(crlf).image_size, cv::Size(320, 240));
}

TEST(StereoCalibration, FileRoundTrip) {
  const easel::testing::ScratchDir dir;
  const auto c = parse_stereo_calibration(minimal_yaml(true, true));
  write_stereo_calibration(dir / "stereo.yml", c);
  const auto back = read_stereo_calibration(dir / "stereo.yml");
  EXPECT_LT(cv::norm(back.P2, c.P2, cv::NORM_INF), 1e-9);
  EXPECT_THROW((void)read_stereo_calibration(dir / "absent.yml"), std::invalid_argument);
}

}  // namespace
}  // namespace easel::perception
