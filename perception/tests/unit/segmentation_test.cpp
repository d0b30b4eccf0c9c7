#include "easel/perception/segmentation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

namespace easel::perception {
namespace {

// A noisy picture of a disc (foreground colour) on a background colour.
cv::Mat disc_image(cv::Size size, cv::Point centre, int radius, cv::Scalar fg, cv::Scalar bg,
                   unsigned seed = 7) {
  cv::Mat img(size, CV_8UC3, bg);
  cv::circle(img, centre, radius, fg, cv::FILLED);
  cv::Mat noise(size, CV_8UC3);
  cv::theRNG().state = seed;
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(4));
  cv::Mat out;
  cv::add(img, noise, out, cv::noArray(), CV_8UC3);
  return out;
}

cv::Mat band_trimap(const cv::Mat& truth, int r) {
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
  cv::Mat fg, grown;
  cv::erode(truth, fg, k);
  cv::dilate(truth, grown, k);
  cv::Mat t(truth.size(), CV_8UC1, cv::Scalar(kTrimapUnknown));
  t.setTo(kTrimapBackground, grown == 0);
  t.setTo(kTrimapForeground, fg != 0);
  return t;
}

double error_rate(const cv::Mat& mask, const cv::Mat& truth, const cv::Mat& region) {
  const cv::Mat wrong = (mask != truth) & region;
  return static_cast<double>(cv::countNonZero(wrong)) / std::max(1, cv::countNonZero(region));
}

TEST(Segment, RecoversADiscInsideAWideBand) {
  const cv::Size size(160, 120);
  cv::Mat truth(size, CV_8UC1, cv::Scalar(0));
  cv::circle(truth, {80, 60}, 35, cv::Scalar(255), cv::FILLED);
  const cv::Mat img = disc_image(size, {80, 60}, 35, {40, 60, 200}, {180, 170, 60});
  const cv::Mat trimap = band_trimap(truth, 12);
  const auto r = segment(img, trimap);
  ASSERT_EQ(r.mask.type(), CV_8UC1);
  ASSERT_EQ(r.mask.size(), size);
  EXPECT_LT(error_rate(r.mask, truth, trimap == kTrimapUnknown), 0.02);
  // The trimap's sure pixels are never relabelled.
  EXPECT_EQ(cv::countNonZero((trimap == kTrimapForeground) & (r.mask == 0)), 0);
  EXPECT_EQ(cv::countNonZero((trimap == kTrimapBackground) & (r.mask != 0)), 0);
  EXPECT_GT(r.unknown_pixels, 0);
  EXPECT_GE(r.iterations, 1);
}

TEST(Segment, StatesRecordHowPixelsWereLabelled) {
  const cv::Size size(160, 120);
  cv::Mat truth(size, CV_8UC1, cv::Scalar(0));
  cv::circle(truth, {80, 60}, 35, cv::Scalar(255), cv::FILLED);
  const cv::Mat img = disc_image(size, {80, 60}, 35, {40, 60, 200}, {180, 170, 60});
  const cv::Mat trimap = band_trimap(truth, 8);
  const auto r = segment(img, trimap);
  ASSERT_EQ(r.state.type(), CV_8UC1);
  const auto state_is = [&](PixelState s) { return r.state == static_cast<int>(s); };
  EXPECT_EQ(cv::countNonZero(state_is(PixelState::seed) & (trimap == kTrimapUnknown)), 0);
  EXPECT_EQ(cv::countNonZero(state_is(PixelState::seed)),
            cv::countNonZero(trimap != kTrimapUnknown));
  EXPECT_GT(cv::countNonZero(state_is(PixelState::local)), 0);
  // The disc's rim is a strong edge: some growth must have stopped there.
  EXPECT_GT(cv::countNonZero(state_is(PixelState::edge_stop) | state_is(PixelState::ambiguous)), 0);
  const cv::Mat vis = visualize_states(r.state, r.mask);
  EXPECT_EQ(vis.type(), CV_8UC3);
  EXPECT_EQ(vis.size(), size);
}

TEST(Segment, AblationsStillLabelEveryPixel) {
  const cv::Size size(120, 90);
  cv::Mat truth(size, CV_8UC1, cv::Scalar(0));
  cv::rectangle(truth, {30, 20}, {90, 70}, cv::Scalar(255), cv::FILLED);
  cv::Mat img(size, CV_8UC3, cv::Scalar(200, 200, 200));
  img.setTo(cv::Scalar(30, 30, 160), truth);
  const cv::Mat trimap = band_trimap(truth, 6);
  for (int variant = 0; variant < 3; ++variant) {
    SegmentationOptions o;
    o.use_local = variant != 0;
    o.use_global = variant != 1;
    o.use_edge_gate = variant != 2;
    const auto r = segment(img, trimap, o);
    EXPECT_EQ(cv::countNonZero((r.mask != 0) & (r.mask != 255)), 0) << "variant " << variant;
    EXPECT_LT(error_rate(r.mask, truth, trimap == kTrimapUnknown), 0.05) << "variant " << variant;
  }
}

// A ring whose hole shows the background, with the whole hole inside the unknown region: normal
// mode fills it from the surrounding ring, multi-cut mode cuts it out as an edge-enclosed region.
TEST(Segment, MultiCutRecoversAHoleThatNormalModeFills) {
  const cv::Size size(160, 160);
  cv::Mat truth(size, CV_8UC1, cv::Scalar(0));
  cv::circle(truth, {80, 80}, 60, cv::Scalar(255), cv::FILLED);
  cv::circle(truth, {80, 80}, 14, cv::Scalar(0), cv::FILLED);
  cv::Mat img(size, CV_8UC3, cv::Scalar(60, 180, 60));
  img.setTo(cv::Scalar(200, 40, 40), truth);
  cv::Mat trimap(size, CV_8UC1, cv::Scalar(kTrimapForeground));
  cv::Mat outside(size, CV_8UC1, cv::Scalar(255));
  cv::circle(outside, {80, 80}, 70, cv::Scalar(0), cv::FILLED);
  trimap.setTo(kTrimapBackground, outside);
  cv::Mat band(size, CV_8UC1, cv::Scalar(0));
  cv::circle(band, {80, 80}, 70, cv::Scalar(255), cv::FILLED);
  cv::circle(band, {80, 80}, 52, cv::Scalar(0), cv::FILLED);
  trimap.setTo(kTrimapUnknown, band);
  cv::circle(trimap, {80, 80}, 22, cv::Scalar(kTrimapUnknown), cv::FILLED);  // the hole: unknown
  const cv::Mat hole = (truth == 0) & ~outside & (band == 0);

  SegmentationOptions o;
  const auto normal = segment(img, trimap, o);
  EXPECT_EQ(cv::countNonZero(hole & (normal.mask == 0)), 0) << "normal mode keeps one cut";
  o.mode = SegmentationMode::multi_cut;
  const auto multi = segment(img, trimap, o);
  EXPECT_GT(cv::countNonZero(hole & (multi.mask == 0)), 0.95 * cv::countNonZero(hole));
  EXPECT_GT(cv::countNonZero(multi.state == static_cast<int>(PixelState::cut)), 0);
}

// Two objects of the same colour; the trimap marks only the first as sure foreground and leaves a
// wide unknown region around both. Multi-cut mode finds the second as its own cut.
TEST(Segment, MultiCutSeparatesASecondObjectWithoutMarks) {
  const cv::Size size(200, 120);
  cv::Mat img(size, CV_8UC3, cv::Scalar(200, 200, 190));
  cv::Mat truth(size, CV_8UC1, cv::Scalar(0));
  cv::circle(truth, {55, 60}, 30, cv::Scalar(255), cv::FILLED);
  cv::circle(truth, {150, 60}, 22, cv::Scalar(255), cv::FILLED);
  img.setTo(cv::Scalar(40, 40, 170), truth);
  cv::Mat trimap(size, CV_8UC1, cv::Scalar(kTrimapBackground));
  cv::rectangle(trimap, {10, 10}, {190, 110}, cv::Scalar(kTrimapUnknown), cv::FILLED);
  cv::circle(trimap, {55, 60}, 20, cv::Scalar(kTrimapForeground), cv::FILLED);
  cv::Mat second(size, CV_8UC1, cv::Scalar(0));
  cv::circle(second, {150, 60}, 20, cv::Scalar(255), cv::FILLED);

  SegmentationOptions o;
  const auto normal = segment(img, trimap, o);
  EXPECT_LT(cv::countNonZero(second & normal.mask), 0.05 * cv::countNonZero(second));
  o.mode = SegmentationMode::multi_cut;
  const auto multi = segment(img, trimap, o);
  EXPECT_GT(cv::countNonZero(second & multi.mask), 0.95 * cv::countNonZero(second));
  // Two separate foreground components.
  cv::Mat cc;
  EXPECT_EQ(cv::connectedComponents(multi.mask, cc, 8) - 1, 2);
}

TEST(Segment, MattingGivesFractionalAlphaOnlyAtABlurredBoundary) {
  const cv::Size size(160, 120);
  cv::Mat hard(size, CV_8UC1, cv::Scalar(0));
  cv::circle(hard, {80, 60}, 35, cv::Scalar(255), cv::FILLED);
  cv::Mat a;
  hard.convertTo(a, CV_32F, 1.0 / 255);
  cv::GaussianBlur(a, a, cv::Size(), 2.0);
  const cv::Vec3f f(40, 60, 200), b(180, 170, 60);
  cv::Mat img(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const float al = a.at<float>(y, x);
      const cv::Vec3f c = al * f + (1 - al) * b;
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(c);
    }
  }
  const cv::Mat trimap = band_trimap(hard, 10);
  SegmentationOptions o;
  o.mode = SegmentationMode::matting;
  const auto r = segment(img, trimap, o);
  cv::Mat truth8;
  a.convertTo(truth8, CV_8U, 255);
  cv::Mat diff;
  cv::absdiff(r.alpha, truth8, diff);
  const cv::Mat unknown = trimap == kTrimapUnknown;
  const double mean_err = cv::mean(diff, unknown)[0] / 255.0;
  cv::Mat hard_diff;
  cv::absdiff(r.mask, truth8, hard_diff);
  const double hard_err = cv::mean(hard_diff, unknown)[0] / 255.0;
  EXPECT_LT(mean_err, 0.5 * hard_err) << "matting must beat the hard cut on a soft edge";
  EXPECT_GT(cv::countNonZero(r.state == static_cast<int>(PixelState::matte)), 0);
  EXPECT_EQ(cv::countNonZero((r.alpha != 0) & (r.alpha != 255) & (trimap != kTrimapUnknown)), 0);
}

// A vertical boundary, sharp in the top half and blurred in the bottom half, between two
// textured regions: the mixing band is narrow where the edge is sharp and wide where it is blurred.
// Against the stop-state band (about a fixed width) its alpha is better at the sharp edge and
// about as good at the blurred one.
TEST(Segment, MixingBandFollowsTheBlurOfTheEdge) {
  const cv::Size size(200, 120);
  std::mt19937 rng(5);
  std::normal_distribution<float> grain(0.F, 6.F);
  cv::Mat img(size, CV_8UC3);
  cv::Mat truth(size, CV_8UC1);
  cv::Mat hard(size, CV_8UC1);
  for (int y = 0; y < size.height; ++y) {
    const double sigma = y < size.height / 2 ? 0.4 : 3.0;
    for (int x = 0; x < size.width; ++x) {
      const double a = 0.5 * std::erfc(-(x - 99.5) / (sigma * std::sqrt(2.0)));
      // Textures: stripes and grain on both sides.
      const cv::Vec3f f(40.F + 25.F * static_cast<float>((x / 3 + y / 5) % 2) + grain(rng),
                        80.F + grain(rng), 190.F + grain(rng));
      const cv::Vec3f b(170.F + grain(rng),
                        150.F + 20.F * static_cast<float>((y / 4) % 2) + grain(rng),
                        60.F + grain(rng));
      const cv::Vec3f c = static_cast<float>(a) * f + static_cast<float>(1 - a) * b;
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(c);
      truth.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(a * 255.0);
      hard.at<std::uint8_t>(y, x) = x >= 100 ? 255 : 0;
    }
  }
  const cv::Mat trimap = band_trimap(hard, 12);
  SegmentationOptions o;
  o.mode = SegmentationMode::matting;
  const auto mixing = segment(img, trimap, o);
  o.matting_band = MattingBand::stop_states;
  const auto stops = segment(img, trimap, o);
  const cv::Mat band = (mixing.state == static_cast<int>(PixelState::matte)) |
                       (mixing.state == static_cast<int>(PixelState::mixed));
  // The mixing evidence shows in the state map, mostly at the blurred half.
  const cv::Mat mixed = mixing.state == static_cast<int>(PixelState::mixed);
  const cv::Rect top(0, 5, size.width, size.height / 2 - 10);
  const cv::Rect bottom(0, size.height / 2 + 5, size.width, size.height / 2 - 10);
  const double top_width = cv::countNonZero(band(top)) / static_cast<double>(top.height);
  const double bottom_width = cv::countNonZero(band(bottom)) / static_cast<double>(bottom.height);
  EXPECT_LE(top_width, 7.0);
  EXPECT_GE(bottom_width, top_width + 4.0);
  EXPECT_GT(cv::countNonZero(mixed(bottom)), cv::countNonZero(mixed(top)));
  auto error = [&](const cv::Mat& alpha, const cv::Rect& part) {
    cv::Mat diff;
    cv::absdiff(alpha(part), truth(part), diff);
    return cv::mean(diff, (trimap == kTrimapUnknown)(part))[0];
  };
  EXPECT_LT(error(mixing.alpha, top), error(stops.alpha, top));
  EXPECT_LE(error(mixing.alpha, bottom), error(stops.alpha, bottom) + 0.5);
}

TEST(Segment, MattingBandOptionsAreChecked) {
  SegmentationOptions o;
  o.matting_mixing_ratio = 0;
  EXPECT_THROW(validate_options(o), std::invalid_argument);
  o = {};
  o.matting_probe_radius = 0;
  EXPECT_THROW(validate_options(o), std::invalid_argument);
  // No room for samples between the probe and the search radius.
  o = {};
  o.matting_probe_radius = 14;
  o.matting_search_radius = 15;
  EXPECT_THROW(validate_options(o), std::invalid_argument);
  o.matting_band = MattingBand::stop_states;  // then the probe radius is unused
  EXPECT_NO_THROW(validate_options(o));
  EXPECT_EQ(matting_band_from_string(to_string(MattingBand::stop_states)),
            MattingBand::stop_states);
  EXPECT_THROW((void)matting_band_from_string("fixed"), std::invalid_argument);
}

TEST(EstimateAlpha, ProjectsOntoTheColourLine) {
  cv::Mat img(1, 5, CV_8UC3);
  img.at<cv::Vec3b>(0, 0) = {0, 0, 0};
  img.at<cv::Vec3b>(0, 1) = {0, 0, 0};
  img.at<cv::Vec3b>(0, 2) = {100, 100, 100};  // 100/200 of the way from black to grey-200
  img.at<cv::Vec3b>(0, 3) = {200, 200, 200};
  img.at<cv::Vec3b>(0, 4) = {200, 200, 200};
  cv::Mat mask = (cv::Mat_<std::uint8_t>(1, 5) << 0, 0, 0, 255, 255);
  cv::Mat band = (cv::Mat_<std::uint8_t>(1, 5) << 0, 0, 255, 0, 0);
  const cv::Mat alpha = estimate_alpha(img, mask, band, 2, 3);
  EXPECT_NEAR(alpha.at<std::uint8_t>(0, 2), 127, 1);
  EXPECT_EQ(alpha.at<std::uint8_t>(0, 0), 0);
  EXPECT_EQ(alpha.at<std::uint8_t>(0, 4), 255);
}

// Alpha that follows a grey ramp linearly, each band pixel's estimate off by ±60 in a checkerboard
// (per-pixel sampling decides each pixel alone): the guided filter brings the band back near the
// ramp, leaves the outside alone, and radius 0 changes nothing.
TEST(RefineAlpha, RestoresTheLinearRelationBetweenAlphaAndColour) {
  constexpr int kWidth = 40;
  cv::Mat img(9, kWidth, CV_8UC3), truth(9, kWidth, CV_8UC1), noisy(9, kWidth, CV_8UC1);
  cv::Mat band(9, kWidth, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const int ramp = std::clamp((x - 10) * 255 / 20, 0, 255);
      img.at<cv::Vec3b>(y, x) = cv::Vec3b::all(static_cast<std::uint8_t>(ramp));
      truth.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(ramp);
      const bool in_band = x >= 12 && x < 28;
      band.at<std::uint8_t>(y, x) = in_band ? 255 : 0;
      const int error = in_band ? ((x + y) % 2 == 0 ? 60 : -60) : 0;
      noisy.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(ramp + error);
    }
  }
  const cv::Mat refined = refine_alpha(img, noisy, band, 2, 0.01);
  cv::Mat before, after;
  cv::absdiff(noisy, truth, before);
  cv::absdiff(refined, truth, after);
  EXPECT_LT(cv::mean(after, band)[0], 0.5 * cv::mean(before, band)[0]);
  EXPECT_EQ(cv::countNonZero((refined != noisy) & (band == 0)), 0) << "outside the band";
  EXPECT_EQ(cv::countNonZero(refine_alpha(img, noisy, band, 0, 0.01) != noisy), 0);
  EXPECT_THROW((void)refine_alpha(img, noisy, band, 2, 0.0), std::invalid_argument);
  EXPECT_THROW((void)refine_alpha(img, noisy(cv::Rect(0, 0, 10, 9)).clone(), band, 2, 0.01),
               std::invalid_argument);
}

// Filtering only the band's neighbourhood gives what filtering the whole image gives there: the
// output reaches two windows' worth of pixels (the mean of window means).
TEST(RefineAlpha, ABandsNeighbourhoodIsEnoughForTheExactResult) {
  cv::RNG rng(20261218);
  cv::Mat img(60, 80, CV_8UC3), alpha(60, 80, CV_8UC1);
  rng.fill(img, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(256));
  rng.fill(alpha, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(256));
  cv::Mat small_band(img.size(), CV_8UC1, cv::Scalar(0));
  small_band(cv::Rect(30, 20, 12, 9)).setTo(255);
  const cv::Mat whole(img.size(), CV_8UC1, cv::Scalar(255));
  for (const int radius : {1, 2, 4}) {
    const cv::Mat from_band = refine_alpha(img, alpha, small_band, radius, 0.01);
    const cv::Mat from_whole = refine_alpha(img, alpha, whole, radius, 0.01);
    EXPECT_EQ(cv::countNonZero((from_band != from_whole) & small_band), 0) << "radius " << radius;
  }
  EXPECT_THROW((void)refine_alpha(img, alpha, small_band, 51, 0.01), std::invalid_argument);
}

class SegmentBadInput : public ::testing::Test {
 protected:
  cv::Mat img = cv::Mat(40, 50, CV_8UC3, cv::Scalar(10, 20, 30));
  cv::Mat trimap = [] {
    cv::Mat t(40, 50, CV_8UC1, cv::Scalar(kTrimapUnknown));
    t(cv::Rect(0, 0, 5, 40)).setTo(kTrimapBackground);
    t(cv::Rect(20, 15, 10, 10)).setTo(kTrimapForeground);
    return t;
  }();
  static std::string message_of(const std::function<void()>& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "<no exception>";
  }
};

TEST_F(SegmentBadInput, NoSureForeground) {
  trimap.setTo(kTrimapUnknown, trimap == kTrimapForeground);
  EXPECT_NE(message_of([&] { (void)segment(img, trimap); }).find("no sure-foreground"),
            std::string::npos);
}

TEST_F(SegmentBadInput, NoSureBackground) {
  trimap.setTo(kTrimapUnknown, trimap == kTrimapBackground);
  EXPECT_NE(message_of([&] { (void)segment(img, trimap); }).find("no sure-background"),
            std::string::npos);
}

TEST_F(SegmentBadInput, SizeMismatch) {
  const cv::Mat small = trimap(cv::Rect(0, 0, 30, 40)).clone();
  EXPECT_NE(
      message_of([&] { (void)segment(img, small); }).find("trimap is 30x40 but image is 50x40"),
      std::string::npos);
}

TEST_F(SegmentBadInput, NonEightBitImagesAndTrimaps) {
  cv::Mat img16;
  img.convertTo(img16, CV_16UC3);
  EXPECT_NE(message_of([&] { (void)segment(img16, trimap); }).find("image must be 8-bit"),
            std::string::npos);
  cv::Mat grey(40, 50, CV_8UC1, cv::Scalar(0));
  EXPECT_NE(message_of([&] { (void)segment(grey, trimap); }).find("image must be 8-bit 3-channel"),
            std::string::npos);
  cv::Mat trimap_f;
  trimap.convertTo(trimap_f, CV_32F);
  EXPECT_NE(message_of([&] { (void)segment(img, trimap_f); }).find("trimap must be 8-bit"),
            std::string::npos);
  EXPECT_NE(message_of([&] { (void)segment(cv::Mat(), trimap); }).find("image is empty"),
            std::string::npos);
}

TEST_F(SegmentBadInput, TrimapValuesOutsideTheConvention) {
  trimap.at<std::uint8_t>(3, 7) = 100;
  EXPECT_NE(message_of([&] { (void)segment(img, trimap); }).find("value 100 at (7, 3)"),
            std::string::npos);
}

TEST_F(SegmentBadInput, OptionsNameTheField) {
  SegmentationOptions o;
  o.edge_gate = -1;
  EXPECT_NE(message_of([&] { (void)segment(img, trimap, o); }).find("options.edge_gate"),
            std::string::npos);
  o = {};
  o.histogram_bins = 1;
  EXPECT_NE(message_of([&] { validate_options(o); }).find("options.histogram_bins"),
            std::string::npos);
  EXPECT_NE(message_of([&] { (void)segmentation_mode_from_string("fast"); }).find("\"fast\""),
            std::string::npos);
}

}  // namespace
}  // namespace easel::perception
