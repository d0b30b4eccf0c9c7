#include <gtest/gtest.h>

#include "easel/planning/canvas.hpp"
#include "easel/planning/feedback.hpp"
#include "synthetic_target.hpp"

namespace easel::planning {
namespace {

const perception::Lab kRed = perception::srgb_to_lab(cv::Vec3b(200, 30, 30));

TEST(Canvas, AFullLoadCoversTheFootprintOpaquely) {
  Canvas c({100, 50}, 1.0);
  c.dip(0, kRed);
  c.paint_stroke({{10, 25}, {40, 25}}, 5.0);
  EXPECT_EQ(c.painted().at<unsigned char>(25, 25), 255);
  EXPECT_EQ(c.painted().at<unsigned char>(29, 25), 255);
  EXPECT_EQ(c.painted().at<unsigned char>(25, 60), 0);
  const cv::Vec3f v = c.lab().at<cv::Vec3f>(25, 25);
  EXPECT_FLOAT_EQ(v[0], kRed.L) << "opaque: the paint's colour exactly";
  const cv::Rect band(12, 22, 26, 6);
  EXPECT_EQ(cv::countNonZero(c.painted()(band)), band.area());
}

TEST(Canvas, CoverageFadesWithDistanceAndADipRestoresIt) {
  PaintModelOptions o;
  o.capacity_mm = 100.0;
  o.opaque_load = 0.5;
  Canvas c({400, 40}, 1.0, o);
  c.dip(0, kRed);
  c.paint_stroke({{5, 20}, {95, 20}}, 4.0);  // ~98 mm used: the brush is nearly dry at the end
  EXPECT_LT(c.load(), 0.05);
  const double start = cv::countNonZero(c.painted()(cv::Rect(6, 17, 30, 6))) / 180.0;
  const double end = cv::countNonZero(c.painted()(cv::Rect(64, 17, 30, 6))) / 180.0;
  EXPECT_GT(start, 0.99);
  EXPECT_LT(end, 0.7) << "dry-brush gaps near the end of the load";
  c.dip(0, kRed);
  EXPECT_DOUBLE_EQ(c.load(), 1.0);
  c.paint_stroke({{64, 20}, {94, 20}}, 4.0);
  EXPECT_GT(cv::countNonZero(c.painted()(cv::Rect(66, 17, 26, 6))) / 156.0, 0.99);
  c.wash();
  const int before = cv::countNonZero(c.painted());
  c.paint_stroke({{200, 20}, {300, 20}}, 4.0);
  EXPECT_EQ(cv::countNonZero(c.painted()), before) << "a washed brush carries no paint";
}

TEST(Canvas, TakesAFootprintRadiusPerPoint) {
  Canvas c({100, 100}, 1.0);
  c.dip(0, kRed);
  c.paint_stroke({{20, 50}, {80, 50}}, std::vector<double>{2.0, 10.0});
  EXPECT_EQ(c.painted().at<unsigned char>(56, 78), 255);
  EXPECT_EQ(c.painted().at<unsigned char>(56, 22), 0);
  EXPECT_THROW(c.paint_stroke({{1, 1}}, std::vector<double>{}), std::invalid_argument);
  EXPECT_THROW(Canvas({0, 10}, 1.0), std::invalid_argument);
}

TEST(Feedback, EachRoundAtLeastHalvesTheUncoveredAreaAndEndsNearTheTarget) {
  const auto t = testing::three_band_ellipse({200, 150});
  const perception::WindowedOrientationField field(t.mask);
  FeedbackOptions o;
  o.planner.radii_mm = {6.0, 3.0, 1.5};
  o.planner.max_stroke_length_mm = 60.0;
  o.logistics.dip_interval_mm = 80.0;
  o.paint.capacity_mm = 100.0;  // the open-loop plan runs the brush half dry: gaps to find
  o.feedback_radii_mm = {3.0, 1.5, 0.5};
  // Every stroke that helps, however small (the economy rules are tested below).
  o.planner.min_gain_mm2 = 0.0;
  o.max_round_share = 0.0;
  o.min_colour_gain_mm2 = 0.0;
  o.min_repair_gain_mm2 = 0.0;
  const auto r = paint_with_feedback(t.labels, t.mask, t.palette, field,
                                     testing::unit_mapping(t.mask.size()), o);
  ASSERT_GE(r.rounds.size(), 2U);
  EXPECT_GT(r.rounds[0].score.uncovered_px, 0) << "the paint model should leave gaps open-loop";
  for (std::size_t k = 1; k < r.rounds.size(); ++k) {
    EXPECT_LE(2 * r.rounds[k].score.uncovered_px, r.rounds[k - 1].score.uncovered_px)
        << "round " << k;
  }
  EXPECT_GE(r.rounds.back().score.covered_percent, 99.0);
  EXPECT_LE(r.rounds.back().score.mean_delta_e76, 3.0);
  EXPECT_LT(r.rounds.back().score.mean_delta_e76, r.rounds[0].score.mean_delta_e76);
}

// The same half-dry painting with the default stroke economy, and with a budget.
TEST(Feedback, TheStrokeEconomyPaintsAsWellWithFewerStrokesAndKeepsTheBudget) {
  const auto t = testing::three_band_ellipse({200, 150});
  const perception::WindowedOrientationField field(t.mask);
  const auto mapping = testing::unit_mapping(t.mask.size());
  FeedbackOptions o;
  o.planner.radii_mm = {6.0, 3.0, 1.5};
  o.planner.max_stroke_length_mm = 60.0;
  o.logistics.dip_interval_mm = 80.0;
  o.paint.capacity_mm = 100.0;
  o.feedback_radii_mm = {3.0, 1.5, 0.5};
  FeedbackOptions every = o;
  every.planner.min_gain_mm2 = 0.0;
  every.max_round_share = 0.0;
  every.min_colour_gain_mm2 = 0.0;
  every.min_repair_gain_mm2 = 0.0;
  const auto all = paint_with_feedback(t.labels, t.mask, t.palette, field, mapping, every);
  const auto lean = paint_with_feedback(t.labels, t.mask, t.palette, field, mapping, o);
  const auto total = [](const auto& result) {
    int n = 0;
    for (const auto& r : result.rounds)
      n += r.strokes;
    return n;
  };
  EXPECT_LT(total(lean), total(all));
  EXPECT_LE(lean.rounds.back().score.mean_delta_e76, all.rounds.back().score.mean_delta_e76 + 1.0);
  EXPECT_GE(lean.rounds.back().score.covered_percent, 99.0);
  for (std::size_t k = 1; k < lean.rounds.size(); ++k)
    EXPECT_LE(2 * lean.rounds[k].strokes, lean.rounds[0].strokes) << "round " << k;

  o.max_strokes = total(lean) / 2;
  const auto budgeted = paint_with_feedback(t.labels, t.mask, t.palette, field, mapping, o);
  EXPECT_LE(total(budgeted), o.max_strokes);
  EXPECT_EQ(budgeted.rounds[0].strokes, round0_strokes(o)) << "round 0 keeps two thirds";
  EXPECT_GT(budgeted.rounds.size(), 1U) << "and the feedback rounds share the rest";
  EXPECT_LT(budgeted.rounds.back().score.mean_delta_e76, budgeted.rounds[0].score.mean_delta_e76);
}

TEST(Feedback, UnderABudgetStrokesThatRemoveMoreErrorGoFirst) {
  // The first band's colour is near the paper, the others far from it: by pixels, the budget
  // would spend strokes on the wide light band that leave the canvas nearly as wrong as paper.
  const auto t = testing::three_band_ellipse({200, 150});
  const perception::WindowedOrientationField field(t.mask);
  const auto mapping = testing::unit_mapping(t.mask.size());
  FeedbackOptions o;
  o.max_rounds = 0;
  o.planner.radii_mm = {6.0, 3.0, 1.5};
  o.planner.max_stroke_length_mm = 60;
  o.max_strokes = 12;
  const auto by_error = paint_with_feedback(t.labels, t.mask, t.palette, field, mapping, o);
  o.worth_by_error = false;
  const auto by_pixels = paint_with_feedback(t.labels, t.mask, t.palette, field, mapping, o);
  ASSERT_EQ(by_error.rounds[0].strokes, by_pixels.rounds[0].strokes);
  EXPECT_LT(by_error.rounds[0].score.mean_delta_e76, by_pixels.rounds[0].score.mean_delta_e76);

  const cv::Mat target = target_lab(t.labels, t.mask, t.palette, o.paint.paper);
  const cv::Mat e = delta_e76_image(o.paint.paper, target, t.mask);
  const cv::Vec3f at = target.at<cv::Vec3f>(75, 100);
  const cv::Vec3f paper(o.paint.paper.L, o.paint.paper.a, o.paint.paper.b);
  EXPECT_NEAR(e.at<float>(75, 100), cv::norm(at - paper), 1e-3);
  EXPECT_EQ(e.at<float>(0, 0), 0.0F) << "outside the mask";
}

TEST(StrokePlanner, KeepBestStrokesKeepsTheMostWorthInPlannedOrder) {
  std::vector<Stroke> plan(5);
  const int gains[] = {4, 9, 1, 9, 6};
  for (int i = 0; i < 5; ++i) {
    plan[static_cast<std::size_t>(i)].worth = gains[i];
    plan[static_cast<std::size_t>(i)].colour = i;
  }
  const auto kept = keep_best_strokes(plan, 3);
  ASSERT_EQ(kept.size(), 3U);
  EXPECT_EQ(kept[0].colour, 1);
  EXPECT_EQ(kept[1].colour, 3);
  EXPECT_EQ(kept[2].colour, 4);
  EXPECT_EQ(keep_best_strokes(plan, 9).size(), 5U);
}

TEST(Feedback, RejectsBadOptions) {
  const auto t = testing::three_band_ellipse();
  const perception::WindowedOrientationField field(t.mask);
  FeedbackOptions o;
  o.max_rounds = -1;
  EXPECT_THROW((void)paint_with_feedback(t.labels, t.mask, t.palette, field,
                                         testing::unit_mapping(t.mask.size()), o),
               std::invalid_argument);
  o = {};
  o.feedback_radii_mm = {1.0, 2.0};
  EXPECT_THROW((void)paint_with_feedback(t.labels, t.mask, t.palette, field,
                                         testing::unit_mapping(t.mask.size()), o),
               std::invalid_argument);
}

}  // namespace
}  // namespace easel::planning
