#include "easel/perception/background_subtraction.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "synthetic_stereo.hpp"

namespace easel::perception {
namespace {

using testing::ellipse_mask;
using testing::render_planes;

double iou(const cv::Mat& a, const cv::Mat& b) {
  const double inter = cv::countNonZero(a & b);
  const double uni = cv::countNonZero(a | b);
  return uni > 0 ? inter / uni : 0.0;
}

DisparityOptions options32() {
  DisparityOptions o;
  o.num_disparities = 32;
  return o;
}

struct Scene {
  testing::SyntheticPair empty, full;
  DisparityMap empty_disparity, full_disparity;
};

Scene make_scene(cv::Size size, const cv::Mat& object, int d_bg, int d_obj) {
  Scene s;
  s.empty = render_planes(size, d_bg, {}, 0, 5U);
  s.full = render_planes(size, d_bg, object, d_obj, 5U);
  s.empty_disparity = compute_disparity(s.empty.left, s.empty.right, options32());
  s.full_disparity = compute_disparity(s.full.left, s.full.right, options32());
  return s;
}

TEST(BackgroundSubtraction, FindsTheNearerObject) {
  const cv::Size size(320, 240);
  const cv::Mat object = ellipse_mask(size, {180, 120}, {60, 70});
  const Scene s = make_scene(size, object, 8, 20);
  const auto model = build_background_model({s.empty_disparity});
  const auto result = subtract_background(s.full_disparity, model, s.full.left, s.empty.left, {});
  ASSERT_EQ(result.mask.type(), CV_8U);
  EXPECT_GT(iou(result.mask, object), 0.9);
  EXPECT_EQ(result.components_kept, 1);
  EXPECT_GT(result.pixels_nearer, 0);
  EXPECT_NEAR(result.foreground_fraction(), cv::countNonZero(object) / 76800.0, 0.02);
}

TEST(BackgroundSubtraction, UnseenBackgroundUsesTheGate) {
  const cv::Size size(320, 240);
  const cv::Mat object = ellipse_mask(size, {180, 120}, {50, 60});
  const Scene s = make_scene(size, object, 8, 20);
  auto model = build_background_model({s.empty_disparity});
  // Pretend the empty scene was textureless around the object: no background disparity there.
  const cv::Rect blind(100, 40, 170, 170);
  model.validity(blind).setTo(0.F);
  model.disparity(blind).setTo(DisparityMap::kInvalidDisparity);
  BackgroundSubtractionOptions o;
  o.colour_cue = false;
  o.colour_veto = false;
  const auto automatic = subtract_background(s.full_disparity, model, {}, {}, o);
  EXPECT_GT(automatic.pixels_gated, 0);
  EXPECT_GT(iou(automatic.mask, object), 0.9);
  EXPECT_NEAR(automatic.gate_used.min_disparity, 8.F + o.margin, 0.3F);

  // A workspace gate that excludes the object's disparity finds nothing there.
  o.unseen_gate = DisparityGate{25.F, 40.F};
  EXPECT_THROW((void)subtract_background(s.full_disparity, model, {}, {}, o), NoForegroundError);
}

TEST(BackgroundSubtraction, ColourCueCoversInvalidDisparity) {
  const cv::Size size(320, 240);
  const cv::Mat object = ellipse_mask(size, {180, 120}, {50, 60});
  const Scene s = make_scene(size, object, 8, 20);
  const auto model = build_background_model({s.empty_disparity});
  DisparityMap scene = s.full_disparity;
  scene.valid = scene.valid.clone();
  scene.disparity = scene.disparity.clone();
  const cv::Rect dead(160, 100, 40, 40);  // inside the object: the matcher failed there
  scene.valid(dead).setTo(0);
  scene.disparity(dead).setTo(DisparityMap::kInvalidDisparity);
  BackgroundSubtractionOptions o;
  o.fill_holes = false;
  const auto with_colour = subtract_background(scene, model, s.full.left, s.empty.left, o);
  EXPECT_GT(with_colour.pixels_colour, 1000);
  EXPECT_GT(cv::countNonZero(with_colour.mask(dead)), 0.9 * dead.area());
  o.colour_cue = false;
  o.colour_veto = false;
  const auto without = subtract_background(scene, model, {}, {}, o);
  EXPECT_LT(cv::countNonZero(without.mask(dead)), 0.2 * dead.area());
  o.fill_holes = true;
  const auto filled = subtract_background(scene, model, {}, {}, o);
  EXPECT_EQ(cv::countNonZero(filled.mask(dead)), dead.area());
}

TEST(BackgroundSubtraction, ColourVetoRemovesFatteningThatStillShowsTheBackground) {
  const cv::Size size(320, 240);
  const cv::Mat object = ellipse_mask(size, {180, 120}, {50, 60});
  const Scene s = make_scene(size, object, 8, 20);
  const auto model = build_background_model({s.empty_disparity});
  // A matcher that fattens the object by 8 pixels all round (block matching near depth edges does).
  DisparityMap fat{s.full_disparity.disparity.clone(), s.full_disparity.valid.clone()};
  cv::Mat ring;
  cv::dilate(object, ring, cv::Mat(), {-1, -1}, 8);
  ring &= ~object;
  fat.disparity.setTo(20.F, ring);
  fat.valid.setTo(255, ring);
  BackgroundSubtractionOptions o;
  o.colour_veto = false;
  const auto fattened = subtract_background(fat, model, s.full.left, s.empty.left, o);
  EXPECT_GT(cv::countNonZero(fattened.mask & ring), 0.9 * cv::countNonZero(ring));
  o.colour_veto = true;
  const auto vetoed = subtract_background(fat, model, s.full.left, s.empty.left, o);
  EXPECT_GT(vetoed.pixels_vetoed, cv::countNonZero(ring) / 2);
  EXPECT_LT(cv::countNonZero(vetoed.mask & ring), 0.1 * cv::countNonZero(ring));
  EXPECT_GT(iou(vetoed.mask, object), 0.95);
}

TEST(BackgroundSubtraction, ModelIsThePerPixelMedianWithValidity) {
  DisparityMap a, b, c;
  a.disparity = (cv::Mat_<float>(1, 3) << 4.F, 5.F, -1.F);
  b.disparity = (cv::Mat_<float>(1, 3) << 6.F, -1.F, -1.F);
  c.disparity = (cv::Mat_<float>(1, 3) << 5.F, 9.F, -1.F);
  for (auto* m : {&a, &b, &c})
    m->valid = m->disparity >= 0.F;
  const auto model = build_background_model({a, b, c});
  EXPECT_EQ(model.frames, 3);
  EXPECT_FLOAT_EQ(model.disparity.at<float>(0, 0), 5.F);
  EXPECT_FLOAT_EQ(model.validity.at<float>(0, 0), 1.F);
  EXPECT_FLOAT_EQ(model.validity.at<float>(0, 1), 2.F / 3.F);
  EXPECT_GE(model.disparity.at<float>(0, 1), 5.F);
  EXPECT_FLOAT_EQ(model.disparity.at<float>(0, 2), DisparityMap::kInvalidDisparity);
  EXPECT_FLOAT_EQ(model.validity.at<float>(0, 2), 0.F);
}

TEST(BackgroundSubtraction, RefusesBadInputs) {
  EXPECT_THROW((void)build_background_model({}), std::invalid_argument);
  const cv::Size size(320, 240);
  const cv::Mat object = ellipse_mask(size, {180, 120}, {60, 70});
  const Scene s = make_scene(size, object, 8, 20);
  const auto model = build_background_model({s.empty_disparity});

  DisparityMap dead;
  dead.disparity = cv::Mat(size, CV_32F, cv::Scalar(DisparityMap::kInvalidDisparity));
  dead.valid = cv::Mat::zeros(size, CV_8U);
  try {
    (void)subtract_background(dead, model, s.full.left, s.empty.left, {});
    FAIL() << "no error for an all-invalid disparity";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("invalid everywhere"), std::string::npos);
  }
  // The empty scene against itself: nothing is nearer, and that is said, not returned as an empty
  // mask.
  EXPECT_THROW((void)subtract_background(s.empty_disparity, model, s.empty.left, s.empty.left, {}),
               NoForegroundError);
  // The colour cue needs both images.
  EXPECT_THROW((void)subtract_background(s.full_disparity, model, {}, {}, {}),
               std::invalid_argument);
  BackgroundSubtractionOptions o;
  o.min_background_validity = 1.5;
  EXPECT_THROW((void)subtract_background(s.full_disparity, model, s.full.left, s.empty.left, o),
               std::invalid_argument);
  DisparityMap small;
  small.disparity = s.full_disparity.disparity(cv::Rect(0, 0, 100, 100)).clone();
  small.valid = s.full_disparity.valid(cv::Rect(0, 0, 100, 100)).clone();
  EXPECT_THROW((void)subtract_background(small, model, {}, {}, {}), std::invalid_argument);
  EXPECT_THROW((void)build_background_model({s.empty_disparity, small}), std::invalid_argument);
}

TEST(BackgroundSubtraction, DepthGateMatchesQ) {
  const double f = 400.0, b = 0.08;
  const cv::Mat Q =
      (cv::Mat_<double>(4, 4) << 1, 0, 0, -160, 0, 1, 0, -120, 0, 0, 0, f, 0, 0, 1.0 / b, 0);
  const DisparityGate gate = disparity_gate_from_depth(Q, 0.4, 1.6);
  EXPECT_NEAR(gate.min_disparity, f * b / 1.6, 1e-4);
  EXPECT_NEAR(gate.max_disparity, f * b / 0.4, 1e-4);
  EXPECT_THROW((void)disparity_gate_from_depth(Q, 1.0, 0.5), std::invalid_argument);
  EXPECT_THROW((void)disparity_gate_from_depth(cv::Mat::eye(3, 3, CV_64F), 0.5, 1.0),
               std::invalid_argument);
}

}  // namespace
}  // namespace easel::perception
