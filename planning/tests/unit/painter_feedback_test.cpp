// The feedback loop with a Painter: the 2D model through the painter interface gives the loop it
// always was, and a brush's smallest footprint caps the repair strokes.

#include <gtest/gtest.h>

#include "easel/planning/feedback.hpp"
#include "synthetic_target.hpp"

namespace easel::planning {
namespace {

FeedbackOptions half_dry_options() {
  FeedbackOptions o;
  o.planner.radii_mm = {6.0, 3.0, 1.5};
  o.planner.max_stroke_length_mm = 60.0;
  o.logistics.dip_interval_mm = 80.0;
  o.paint.capacity_mm = 100.0;  // gaps for the feedback rounds to find
  o.feedback_radii_mm = {3.0, 1.5, 0.75, 0.5};
  return o;
}

// Paints on the 2D model and keeps every schedule it was given.
class RecordingPainter final : public Painter {
 public:
  RecordingPainter(cv::Size size, const Palette& palette, const PaintModelOptions& paint)
      : model_(Canvas(size, 1.0, paint), palette) {}
  SensedCanvas paint(const PaintSchedule& schedule, int round) override {
    rounds.push_back(round);
    schedules.push_back(schedule);
    return model_.paint(schedule, round);
  }
  std::vector<int> rounds;
  std::vector<PaintSchedule> schedules;

 private:
  ModelPainter model_;
};

TEST(PainterFeedback, FeedbackRadiiBelowTheSmallestFootprintAreDropped) {
  FeedbackOptions o;
  o.feedback_radii_mm = {6.0, 3.0, 1.5, 0.75, 0.375};
  EXPECT_EQ(feedback_radii(o), o.feedback_radii_mm);
  o.min_feedback_radius_mm = 1.3;
  EXPECT_EQ(feedback_radii(o), (std::vector<double>{6.0, 3.0, 1.5}));
  o.min_feedback_radius_mm = 10.0;
  EXPECT_EQ(feedback_radii(o), std::vector<double>{10.0});
  o.min_feedback_radius_mm = -1.0;
  EXPECT_THROW(validate(o), std::invalid_argument);
}

TEST(PainterFeedback, TheModelThroughThePainterIsTheLoopItWas) {
  const auto t = testing::three_band_ellipse({200, 150});
  const perception::WindowedOrientationField field(t.mask);
  const auto mapping = testing::unit_mapping(t.mask.size());
  const FeedbackOptions o = half_dry_options();
  const auto model = paint_with_feedback(t.labels, t.mask, t.palette, field, mapping, o);
  RecordingPainter painter(t.mask.size(), t.palette, o.paint);
  const auto run = paint_with_feedback(t.labels, t.mask, t.palette, field, mapping, painter, o);
  ASSERT_EQ(run.rounds.size(), model.rounds.size());
  for (std::size_t k = 0; k < run.rounds.size(); ++k) {
    EXPECT_EQ(run.rounds[k].strokes, model.rounds[k].strokes) << "round " << k;
    EXPECT_DOUBLE_EQ(run.rounds[k].score.mean_delta_e76, model.rounds[k].score.mean_delta_e76);
    EXPECT_EQ(painter.rounds[k], static_cast<int>(k));
  }
  cv::Mat differ;
  cv::compare(run.canvas.lab, model.canvas.lab(), differ, cv::CMP_NE);
  EXPECT_EQ(cv::countNonZero(differ.reshape(1)), 0);
}

TEST(PainterFeedback, RepairStrokesAreNeverFinerThanTheSmallestFootprint) {
  const auto t = testing::three_band_ellipse({200, 150});
  const perception::WindowedOrientationField field(t.mask);
  const auto mapping = testing::unit_mapping(t.mask.size());
  FeedbackOptions o = half_dry_options();
  RecordingPainter fine(t.mask.size(), t.palette, o.paint);
  (void)paint_with_feedback(t.labels, t.mask, t.palette, field, mapping, fine, o);
  int fine_strokes = 0;
  for (std::size_t k = 1; k < fine.schedules.size(); ++k) {
    for (const auto& s : fine.schedules[k].strokes)
      fine_strokes += mapping.to_mm(s.radius_px) < 1.3 ? 1 : 0;
  }
  EXPECT_GT(fine_strokes, 0) << "without a floor the loop uses the fine radii";

  o.min_feedback_radius_mm = 1.3;
  RecordingPainter brush(t.mask.size(), t.palette, o.paint);
  (void)paint_with_feedback(t.labels, t.mask, t.palette, field, mapping, brush, o);
  ASSERT_GE(brush.schedules.size(), 2U);
  for (std::size_t k = 1; k < brush.schedules.size(); ++k) {
    for (const auto& s : brush.schedules[k].strokes)
      EXPECT_GE(mapping.to_mm(s.radius_px), 1.3) << "round " << k;
  }
}

// A brush wider than the detail: thin stripes of a second colour across a disc. Dabbing a sliver
// of wrong pixels with a footprint wider than it spoils its right neighbours, which the next round
// dabs back: the repair rounds must not trade wrong pixels around but leave fewer each round, and
// stop once nothing the brush can repair is left.
TEST(PainterFeedback, RepairsWithACoarseBrushNeverLeaveMoreWrongPixels) {
  testing::Target t;
  const cv::Size size(160, 120);
  t.mask = cv::Mat(size, CV_8UC1, cv::Scalar(0));
  cv::circle(t.mask, {80, 60}, 50, cv::Scalar(255), cv::FILLED);
  t.labels = cv::Mat(size, CV_8UC1, cv::Scalar(kNoLabel));
  t.labels.setTo(0, t.mask);
  for (int x = 40; x < 120; x += 9) {
    cv::Mat stripe = t.labels(cv::Rect(x, 0, 2 + (x / 9) % 3, size.height));
    stripe.setTo(1, t.mask(cv::Rect(x, 0, stripe.cols, size.height)));
  }
  for (const cv::Vec3b& rgb : {cv::Vec3b(230, 200, 150), cv::Vec3b(40, 30, 90)})
    t.palette.push_back({rgb, perception::srgb_to_lab(rgb)});
  const perception::WindowedOrientationField field(t.mask);
  const auto mapping = testing::unit_mapping(size);
  FeedbackOptions o;
  o.planner.radii_mm = {6.0, 3.0};
  o.planner.outline = false;
  o.feedback_radii_mm = {3.0};
  o.max_rounds = 6;
  RecordingPainter painter(size, t.palette, o.paint);
  const auto run = paint_with_feedback(t.labels, t.mask, t.palette, field, mapping, painter, o);
  ASSERT_GE(run.rounds.size(), 2U);
  for (std::size_t k = 1; k < run.rounds.size(); ++k) {
    EXPECT_GT(run.rounds[k].strokes, 0) << "a round that plans nothing ends the loop";
    EXPECT_LE(run.rounds[k].score.wrong_px, run.rounds[k - 1].score.wrong_px) << "round " << k;
  }
  EXPECT_LT(run.rounds.size(), static_cast<std::size_t>(o.max_rounds + 1))
      << "the loop keeps dabbing what the brush cannot repair";
  EXPECT_LT(run.rounds.back().score.wrong_px, run.rounds.front().score.wrong_px);

  o.repair_damage_per_gain = 1.0;  // a repair as bad as it is good would never settle
  EXPECT_THROW(validate(o), std::invalid_argument);
}

}  // namespace
}  // namespace easel::planning
