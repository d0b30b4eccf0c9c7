// A person's guidance (box, scribbles, trimap) into the trimap CIFS runs on.

#include "easel/perception/guidance.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace easel::perception {
namespace {

// A mottled grey-green wall with a red-brown disc (the object) in front of it: colours a box can
// tell apart, noise so that no pixel is exactly like its neighbour.
struct Scene {
  cv::Mat image, object;
};
Scene scene(cv::Size size = {240, 180}) {
  Scene s;
  s.image = cv::Mat(size, CV_8UC3, cv::Scalar(120, 140, 110));
  cv::RNG rng(7);
  cv::Mat noise(size, CV_8UC3);
  rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(8));
  s.object = cv::Mat::zeros(size, CV_8UC1);
  cv::circle(s.object, {120, 90}, 50, cv::Scalar(255), cv::FILLED);
  s.image.setTo(cv::Scalar(40, 60, 170), s.object);
  cv::add(s.image, noise, s.image, cv::noArray(), CV_8UC3);
  return s;
}

double iou(const cv::Mat& a, const cv::Mat& b) {
  return static_cast<double>(cv::countNonZero(a & b)) /
         static_cast<double>(cv::countNonZero(a | b));
}

TEST(ReadMarking, ReadsAnAlphamatStyleTrimapByItsThresholds) {
  cv::Mat t(1, 6, CV_8UC1);
  t.at<std::uint8_t>(0, 0) = 0;
  t.at<std::uint8_t>(0, 1) = 40;   // a halo of the background
  t.at<std::uint8_t>(0, 2) = 1;    // the value the exact reader refused
  t.at<std::uint8_t>(0, 3) = 140;  // a noisy unknown
  t.at<std::uint8_t>(0, 4) = 230;  // a halo of the foreground
  t.at<std::uint8_t>(0, 5) = 255;
  const cv::Mat m = read_marking(t, "trimap");
  const std::uint8_t expected[] = {0, 0, 0, 128, 255, 255};
  for (int x = 0; x < 6; ++x)
    EXPECT_EQ(m.at<std::uint8_t>(0, x), expected[x]) << "pixel " << x;
}

TEST(ReadMarking, ATransparentPixelIsUnmarkedWhateverItsColour) {
  cv::Mat bgra(1, 2, CV_8UC4, cv::Scalar(255, 255, 255, 255));
  bgra.at<cv::Vec4b>(0, 1) = {255, 255, 255, 0};
  const cv::Mat m = read_marking(bgra, "scribbles");
  EXPECT_EQ(m.at<std::uint8_t>(0, 0), kTrimapForeground);
  EXPECT_EQ(m.at<std::uint8_t>(0, 1), kTrimapUnknown);
}

TEST(ReadMarking, RefusesWhatIsNotAnEightBitPictureNamingIt) {
  try {
    (void)read_marking(cv::Mat(4, 4, CV_16UC1, cv::Scalar(0)), "scribbles");
    FAIL() << "a 16-bit picture was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("scribbles"), std::string::npos) << e.what();
  }
  MarkingThresholds bad;
  bad.foreground_min = bad.background_max;
  EXPECT_THROW((void)read_marking(cv::Mat(4, 4, CV_8UC1), "trimap", bad), std::invalid_argument);
}

TEST(Guidance, ABoxAloneFindsAnObjectThatDiffersFromItsSurroundings) {
  const Scene s = scene();
  Guidance g;
  g.box = cv::Rect(60, 30, 120, 120);  // the disc's box with 10 px to spare
  const cv::Mat t = guided_trimap(s.image, {}, g);
  EXPECT_EQ(cv::countNonZero((t == kTrimapForeground) & ~s.object), 0) << "a seed on the wall";
  EXPECT_EQ(cv::countNonZero(t(cv::Rect(0, 0, 60, 180)) != kTrimapBackground), 0)
      << "left of the box is not all background";
  const cv::Mat mask = segment(s.image, t).mask;
  EXPECT_GT(iou(mask, s.object), 0.95);
}

TEST(Guidance, TheBoxCutsTrimapAsRoundZeroFindsTheObjectToo) {
  const Scene s = scene();
  Guidance g;
  g.box = cv::Rect(60, 30, 120, 120);
  GuidanceOptions o;
  o.box.choose_by_energy = false;  // the coarse cut's trimap, then the rounds
  const cv::Mat t = guided_trimap(s.image, {}, g, o);
  EXPECT_EQ(cv::countNonZero((t == kTrimapForeground) & ~s.object), 0) << "a seed on the wall";
  EXPECT_GT(iou(segment(s.image, t).mask, s.object), 0.95);
  o.box.cut_iterations = 0;  // the rounds alone, as before the cut
  EXPECT_GT(iou(segment(s.image, guided_trimap(s.image, {}, g, o)).mask, s.object), 0.95);
}

TEST(Guidance, RefusesABadBoxCutOptionNamingIt) {
  const Scene s = scene();
  Guidance g;
  g.box = cv::Rect(60, 30, 120, 120);
  const auto message = [&](auto&& spoil) {
    GuidanceOptions o;
    spoil(o.box);
    try {
      (void)guided_trimap(s.image, {}, g, o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message([](BoxSeedOptions& b) { b.cut_cells = 10; }).find("box.cut_cells"),
            std::string::npos);
  EXPECT_NE(message([](BoxSeedOptions& b) { b.gmm_components = 17; }).find("box.gmm_components"),
            std::string::npos);
  EXPECT_NE(message([](BoxSeedOptions& b) { b.select_margin = 1.0; }).find("box.select_margin"),
            std::string::npos);
  EXPECT_NE(
      message([](BoxSeedOptions& b) { b.gmm_variance_floor = 0; }).find("box.gmm_variance_floor"),
      std::string::npos);
}

TEST(Guidance, ScribblesOverrideTheAutomaticTrimap) {
  const Scene s = scene();
  cv::Mat automatic(s.image.size(), CV_8UC1, cv::Scalar(kTrimapUnknown));
  automatic.setTo(kTrimapForeground, s.object);
  automatic(cv::Rect(0, 0, 20, 20)).setTo(kTrimapBackground);
  Guidance g;
  g.scribbles = cv::Mat(s.image.size(), CV_8UC1, cv::Scalar(kTrimapUnknown));
  cv::line(g.scribbles, {100, 90}, {140, 90}, cv::Scalar(kTrimapBackground), 3);
  const cv::Mat t = guided_trimap(s.image, automatic, g);
  EXPECT_EQ(t.at<std::uint8_t>(90, 120), kTrimapBackground);
  EXPECT_EQ(t.at<std::uint8_t>(60, 120), kTrimapForeground);
  EXPECT_EQ(t.at<std::uint8_t>(5, 5), kTrimapBackground);
}

TEST(Guidance, ScribblesAloneTakeTheImageBorderAsBackgroundWhenNoneIsMarked) {
  const Scene s = scene();
  Guidance g;
  g.scribbles = cv::Mat(s.image.size(), CV_8UC1, cv::Scalar(kTrimapUnknown));
  cv::line(g.scribbles, {100, 90}, {140, 90}, cv::Scalar(kTrimapForeground), 3);
  GuidanceOptions o;
  o.scribbles.cut_iterations = 0;  // the frame rule alone, before the grid's cut
  const cv::Mat t = guided_trimap(s.image, {}, g, o);
  EXPECT_EQ(t.at<std::uint8_t>(0, 0), kTrimapBackground);
  EXPECT_EQ(t.at<std::uint8_t>(179, 239), kTrimapBackground);
  EXPECT_EQ(t.at<std::uint8_t>(1, 1), kTrimapUnknown);
  EXPECT_GT(iou(segment(s.image, t).mask, s.object), 0.95);
  EXPECT_GT(iou(segment(s.image, guided_trimap(s.image, {}, g)).mask, s.object), 0.95);
}

TEST(Guidance, ScribblesAloneLeaveOnlyABandAroundTheGridsCutUnknown) {
  const Scene s = scene();
  Guidance g;
  g.scribbles = cv::Mat(s.image.size(), CV_8UC1, cv::Scalar(kTrimapUnknown));
  cv::line(g.scribbles, {100, 90}, {140, 90}, cv::Scalar(kTrimapForeground), 3);
  cv::line(g.scribbles, {20, 20}, {20, 160}, cv::Scalar(kTrimapBackground), 3);
  const cv::Mat t = guided_trimap(s.image, {}, g);
  EXPECT_EQ(t.at<std::uint8_t>(90, 120), kTrimapForeground) << "the scribble";
  EXPECT_EQ(t.at<std::uint8_t>(90, 90), kTrimapForeground) << "the disc, unmarked";
  EXPECT_EQ(t.at<std::uint8_t>(10, 200), kTrimapBackground) << "the wall, unmarked";
  // Unknown: the band of cut_band px either side of the disc's rim of 2π·50 px, and a cell's
  // worth more.
  const double band = GuidanceOptions{}.scribbles.cut_band + 2;
  EXPECT_LT(cv::countNonZero(t == kTrimapUnknown), 2 * band * 2 * 3.15 * 50);
  EXPECT_EQ(cv::countNonZero((t == kTrimapForeground) & ~s.object), 0) << "sure FG on the wall";
  EXPECT_GT(iou(segment(s.image, t).mask, s.object), 0.95);
}

TEST(Guidance, RefusesABadScribbleCutOptionNamingIt) {
  const Scene s = scene();
  Guidance g;
  g.scribbles = cv::Mat(s.image.size(), CV_8UC1, cv::Scalar(kTrimapUnknown));
  cv::line(g.scribbles, {100, 90}, {140, 90}, cv::Scalar(kTrimapForeground), 3);
  const auto message = [&](auto&& spoil) {
    GuidanceOptions o;
    spoil(o.scribbles);
    try {
      (void)guided_trimap(s.image, {}, g, o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message([](ScribbleCutOptions& c) { c.cut_cells = 10; }).find("scribbles.cut_cells"),
            std::string::npos);
  EXPECT_NE(message([](ScribbleCutOptions& c) {
              c.cut_iterations = -1;
            }).find("scribbles.cut_iterations"),
            std::string::npos);
  EXPECT_NE(
      message([](ScribbleCutOptions& c) { c.refine_band = -1; }).find("scribbles.refine_band"),
      std::string::npos);
  EXPECT_NE(message([](ScribbleCutOptions& c) {
              c.geodesic_weight = -1;
            }).find("scribbles.geodesic_weight"),
            std::string::npos);
  EXPECT_NE(
      message([](ScribbleCutOptions& c) { c.gmm_components = 0; }).find("scribbles.gmm_components"),
      std::string::npos);
}

TEST(Guidance, AUserTrimapReplacesTheAutomaticOne) {
  const Scene s = scene();
  cv::Mat automatic(s.image.size(), CV_8UC1, cv::Scalar(kTrimapBackground));
  automatic(cv::Rect(0, 0, 10, 10)).setTo(kTrimapForeground);
  Guidance g;
  g.trimap = cv::Mat(s.image.size(), CV_8UC1, cv::Scalar(kTrimapUnknown));
  g.trimap.setTo(kTrimapForeground, s.object);
  const cv::Mat t = guided_trimap(s.image, automatic, g);
  EXPECT_EQ(t.at<std::uint8_t>(5, 5), kTrimapUnknown) << "the automatic trimap's foreground";
  EXPECT_EQ(t.at<std::uint8_t>(0, 0), kTrimapBackground) << "the frame";
  EXPECT_EQ(t.at<std::uint8_t>(90, 120), kTrimapForeground);
  EXPECT_EQ(t.at<std::uint8_t>(20, 20), kTrimapUnknown);
}

TEST(Guidance, RefusesWhatCannotMarkAnObjectNamingTheGuidance) {
  const Scene s = scene();
  const auto refusal = [&](const Guidance& g) -> std::string {
    try {
      (void)guided_trimap(s.image, {}, g);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "accepted";
  };
  Guidance off_image;
  off_image.box = cv::Rect(300, 10, 20, 20);
  EXPECT_EQ(refusal(off_image).rfind("box:", 0), 0U) << refusal(off_image);
  Guidance whole;
  whole.box = cv::Rect(-5, -5, 400, 400);
  EXPECT_NE(refusal(whole).find("whole image"), std::string::npos) << refusal(whole);
  Guidance background_only;
  background_only.scribbles = cv::Mat(s.image.size(), CV_8UC1, cv::Scalar(kTrimapBackground));
  EXPECT_EQ(refusal(background_only).rfind("guidance:", 0), 0U) << refusal(background_only);
  Guidance wrong_size;
  wrong_size.scribbles = cv::Mat(10, 10, CV_8UC1, cv::Scalar(kTrimapForeground));
  EXPECT_EQ(refusal(wrong_size).rfind("scribbles:", 0), 0U) << refusal(wrong_size);
  GuidanceOptions bad;
  bad.box.rounds = 0;
  EXPECT_THROW((void)guided_trimap(s.image, {}, off_image, bad), std::invalid_argument);
}

}  // namespace
}  // namespace easel::perception
