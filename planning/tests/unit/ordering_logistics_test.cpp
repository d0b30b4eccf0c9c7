#include <gtest/gtest.h>

#include <random>

#include "easel/planning/logistics.hpp"
#include "easel/planning/ordering.hpp"
#include "easel/planning/stroke_planner.hpp"
#include "synthetic_target.hpp"

namespace easel::planning {
namespace {

std::vector<Stroke> random_strokes(int n, int colours, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 500.0);
  std::vector<Stroke> out;
  for (int i = 0; i < n; ++i) {
    Stroke s;
    s.colour = i % colours;
    s.radius_px = 2;
    const cv::Point2d a(u(rng), u(rng));
    s.points = {a, a + cv::Point2d(10, 3)};
    out.push_back(s);
  }
  return out;
}

Palette grey_palette(int n) {
  Palette p;
  for (int i = 0; i < n; ++i) {
    const auto v = static_cast<unsigned char>(40 + 50 * i);
    p.push_back({cv::Vec3b(v, v, v), perception::srgb_to_lab(cv::Vec3b(v, v, v))});
  }
  return p;
}

TEST(Ordering, PaintsLightColoursFirstByDefault) {
  const Palette p = grey_palette(4);  // index 3 is the lightest
  EXPECT_EQ(colour_sequence(p, ColourOrder::light_to_dark), (std::vector<int>{3, 2, 1, 0}));
  EXPECT_EQ(colour_sequence(p, ColourOrder::dark_to_light), (std::vector<int>{0, 1, 2, 3}));
  const auto ordered = order_strokes(random_strokes(40, 4, 1), p);
  ASSERT_EQ(ordered.size(), 40U);
  for (std::size_t i = 1; i < ordered.size(); ++i) {
    EXPECT_LE(p[static_cast<std::size_t>(ordered[i].colour)].lab.L,
              p[static_cast<std::size_t>(ordered[i - 1].colour)].lab.L + 1e-6);
  }
  EXPECT_THROW((void)colour_order_from_string("rainbow"), std::invalid_argument);
}

TEST(Ordering, NearestNeighbourAndTwoOptCutTravel) {
  const Palette p = grey_palette(2);
  const auto strokes = random_strokes(300, 2, 7);
  OrderingOptions keep;
  keep.optimise_travel = false;
  const double before = travel_length_px(order_strokes(strokes, p, keep));
  OrderingOptions nn_only;
  nn_only.max_two_opt_passes = 0;
  const double nn = travel_length_px(order_strokes(strokes, p, nn_only));
  const double full = travel_length_px(order_strokes(strokes, p));
  EXPECT_LT(nn, 0.5 * before);
  EXPECT_LE(full, nn);
}

TEST(Ordering, RejectsColoursOutsideThePalette) {
  auto strokes = random_strokes(3, 3, 1);
  EXPECT_THROW((void)order_strokes(strokes, grey_palette(2)), std::invalid_argument);
}

TEST(Logistics, DipsEveryLMillimetresAndWashesBetweenColours) {
  const Palette p = grey_palette(3);
  auto strokes = order_strokes(random_strokes(90, 3, 3), p);
  const auto mapping = testing::unit_mapping({500, 500});
  PaintLogisticsOptions o;
  o.dip_interval_mm = 50.0;
  const auto s = schedule_paint(strokes, mapping, o);
  EXPECT_EQ(s.washes, 2);
  double use = 0.0;
  for (const auto& st : s.strokes)
    use += paint_use_mm(st, mapping);
  EXPECT_GE(s.dips, static_cast<int>(use / 50.0));
  // Between consecutive dips no more than L mm of paint is used.
  std::size_t e = 0;
  double since = 0.0;
  for (std::size_t i = 0; i < s.strokes.size(); ++i) {
    while (e < s.events.size() && s.events[e].before_stroke == static_cast<int>(i)) {
      if (s.events[e].kind == PaintEventKind::dip) since = 0.0;
      ++e;
    }
    since += paint_use_mm(s.strokes[i], mapping);
    EXPECT_LE(since, 50.0 + 1e-9);
  }
  o.dip_interval_mm = 0.0;
  EXPECT_THROW((void)schedule_paint(strokes, mapping, o), std::invalid_argument);
}

}  // namespace
}  // namespace easel::planning
