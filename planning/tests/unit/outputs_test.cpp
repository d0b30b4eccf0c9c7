#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "easel/planning/ordering.hpp"
#include "easel/planning/stroke_planner.hpp"
#include "easel/planning/strokes_io.hpp"
#include "easel/planning/trajectory_builder.hpp"
#include "synthetic_target.hpp"

namespace easel::planning {
namespace {

struct Plan {
  testing::Target target;
  CanvasMapping mapping;
  PaintSchedule schedule;
};

Plan small_plan() {
  Plan p;
  p.target = testing::three_band_ellipse();
  p.mapping = fit_image_to_canvas(p.target.mask.size(), 400.0, 300.0, 10.0);
  const perception::WindowedOrientationField field(p.target.mask);
  StrokePlannerOptions o;
  o.radii_mm = {12.0, 6.0};
  auto strokes =
      plan_strokes(p.target.labels, p.target.mask, p.target.palette, field, p.mapping, o);
  p.schedule = schedule_paint(order_strokes(strokes, p.target.palette), p.mapping);
  return p;
}

TEST(CanvasMapping, FitsCentredAndRoundTrips) {
  const auto m = fit_image_to_canvas({200, 100}, 400.0, 300.0, 10.0);
  EXPECT_DOUBLE_EQ(m.mm_per_px, 1.9);  // width-limited: 380 / 200
  EXPECT_DOUBLE_EQ(m.offset_mm.x, 10.0);
  EXPECT_DOUBLE_EQ(m.offset_mm.y, (300.0 - 190.0) / 2);
  const cv::Point2d p(37.25, 80.5);
  const cv::Point2d back = m.to_image(m.to_canvas(p));
  EXPECT_NEAR(back.x, p.x, 1e-9);
  EXPECT_NEAR(back.y, p.y, 1e-9);
  EXPECT_THROW((void)fit_image_to_canvas({200, 100}, 0.0, 300.0), std::invalid_argument);
  EXPECT_THROW((void)fit_image_to_canvas({200, 100}, 100.0, 100.0, 50.0), std::invalid_argument);
}

TEST(StrokesJson, RoundTripsAndRejectsUnknownFields) {
  const Plan p = small_plan();
  const nlohmann::json j = strokes_to_json(p.schedule, p.target.palette, p.mapping, {{"dips", 1}});
  EXPECT_EQ(j["schema"], kStrokesSchema);
  const auto back = strokes_from_json(j);
  ASSERT_EQ(back.schedule.strokes.size(), p.schedule.strokes.size());
  EXPECT_EQ(back.schedule.dips, p.schedule.dips);
  EXPECT_EQ(back.schedule.washes, p.schedule.washes);
  EXPECT_NEAR(back.schedule.strokes[3].points[0].x, p.schedule.strokes[3].points[0].x, 1e-2);
  EXPECT_NEAR(back.schedule.strokes[3].radius_px, p.schedule.strokes[3].radius_px, 1e-9);
  nlohmann::json bad = j;
  bad["strokes"][0]["colr"] = 1;
  try {
    (void)strokes_from_json(bad);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("strokes[0]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("colr"), std::string::npos) << e.what();
  }
  bad = j;
  bad["strokes"][1]["colour"] = 9;
  EXPECT_THROW((void)strokes_from_json(bad), std::invalid_argument);
  // Found by fuzz/strokes_fuzz.cpp: these escaped as nlohmann exceptions, and 2^32 wrapped to
  // colour 0.
  bad = j;
  bad.erase("canvas");
  EXPECT_THROW((void)strokes_from_json(bad), std::invalid_argument);
  bad = j;
  bad["mapping"]["offset_mm"] = "x";
  EXPECT_THROW((void)strokes_from_json(bad), std::invalid_argument);
  bad = j;
  bad["strokes"][0].erase("points_mm");
  EXPECT_THROW((void)strokes_from_json(bad), std::invalid_argument);
  bad = j;
  bad["strokes"][0]["colour"] = 4294967296LL;
  EXPECT_THROW((void)strokes_from_json(bad), std::invalid_argument);
}

TEST(StrokesSvg, HasAGroupPerColourAndBrushWideStrokes) {
  const Plan p = small_plan();
  const std::string svg = strokes_to_svg(p.schedule, p.target.palette, p.mapping);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NE(svg.find("id=\"colour-" + std::to_string(c) + "\""), std::string::npos) << c;
  }
  EXPECT_NE(svg.find("stroke-width=\"24\""), std::string::npos) << "diameter of the 12 mm brush";
  EXPECT_NE(svg.find("width=\"400mm\""), std::string::npos);
}

TEST(TrajectoryBuilder, ApproachesPaintsAndRetractsEveryStroke) {
  const Plan p = small_plan();
  ToolPathOptions o;
  o.travel_height_mm = 25.0;
  o.approach_height_mm = 4.0;
  o.contact_z_mm = -0.5;
  o.hop_height_mm = 9.0;
  const Trajectory t = build_trajectory(p.schedule, p.mapping, o);
  int hops = 0;
  EXPECT_EQ(t.stroke_count(), static_cast<int>(p.schedule.strokes.size()));
  EXPECT_DOUBLE_EQ(t.brush_radius_mm, 12.0);
  int dips = 0, washes = 0;
  for (std::size_t i = 0; i < t.motions.size(); ++i) {
    const Motion& m = t.motions[i];
    dips += m.kind == MotionKind::dip;
    washes += m.kind == MotionKind::wash;
    if (m.kind == MotionKind::paint) {
      ASSERT_GE(i, 1U);
      EXPECT_EQ(t.motions[i - 1].kind, MotionKind::approach);
      EXPECT_DOUBLE_EQ(t.motions[i - 1].points.front().z_mm, 4.0);
      EXPECT_EQ(t.motions[i + 1].kind, MotionKind::retract);
      EXPECT_DOUBLE_EQ(t.motions[i + 1].points.front().z_mm, 4.0) << "lifts to the hover height";
      // To the pots (or the end) at the travel height; to the next stroke of the load, a hop.
      const bool to_pots = i + 2 >= t.motions.size() || t.motions[i + 2].kind == MotionKind::dip ||
                           t.motions[i + 2].kind == MotionKind::wash;
      EXPECT_DOUBLE_EQ(t.motions[i + 1].points.back().z_mm, to_pots ? 25.0 : 9.0) << i;
      if (!to_pots) {
        ++hops;
        ASSERT_EQ(t.motions[i + 2].kind, MotionKind::travel);
        for (const auto& q : t.motions[i + 2].points)
          EXPECT_DOUBLE_EQ(q.z_mm, 9.0) << "a hop stays at the hop height";
      }
      for (const auto& q : m.points)
        EXPECT_DOUBLE_EQ(q.z_mm, -0.5);
      EXPECT_GT(m.radius_mm, 0.0);
    }
  }
  EXPECT_EQ(dips, p.schedule.dips);
  EXPECT_EQ(washes, p.schedule.washes);
  std::set<int> reloads;  // strokes with a dip or wash before them
  for (const auto& ev : p.schedule.events)
    if (ev.before_stroke > 0) reloads.insert(ev.before_stroke);
  EXPECT_EQ(hops, static_cast<int>(p.schedule.strokes.size() - reloads.size()) - 1)
      << "every stroke but the last of each load hops to the next";
  EXPECT_GT(hops, 0);
  // The driver's JSON reader accepts what the builder writes.
  EXPECT_EQ(nlohmann::json(t).get<Trajectory>(), t);
  o.hop_height_mm = 30.0;
  EXPECT_THROW((void)build_trajectory(p.schedule, p.mapping, o), std::invalid_argument);
  o.hop_height_mm = 9.0;
  o.approach_height_mm = 30.0;
  EXPECT_THROW((void)build_trajectory(p.schedule, p.mapping, o), std::invalid_argument);
}

TEST(Palette, ParsesWhatItNeedsAndIgnoresTheRest) {
  const nlohmann::json j = {
      {"colours", {{{"srgb", {10, 20, 30}}, {"lab", {7.5, 1.0, -2.0}}, {"pixels", 99}}}},
      {"method", "whatever"}};
  const Palette p = palette_from_json(j);
  ASSERT_EQ(p.size(), 1U);
  EXPECT_EQ(p[0].srgb, cv::Vec3b(10, 20, 30));
  EXPECT_FLOAT_EQ(p[0].lab.L, 7.5F);
  EXPECT_THROW((void)palette_from_json(nlohmann::json{{"colours", nlohmann::json::array()}}),
               std::invalid_argument);
  EXPECT_THROW((void)palette_from_json(
                   nlohmann::json{{"colours", {{{"srgb", {1, 2}}, {"lab", {1, 2, 3}}}}}}),
               std::invalid_argument);
}

}  // namespace
}  // namespace easel::planning
