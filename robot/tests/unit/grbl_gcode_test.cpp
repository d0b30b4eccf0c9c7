// The execution plan as G-code for a GRBL gantry: the same plan as the other arms.

#include "easel/robot/grbl_gcode.hpp"

#include <gtest/gtest.h>

#include <regex>

#include "../test_scenes.hpp"

namespace easel::robot::grbl {
namespace {

using test::plotter_studio;

Eigen::Vector3d parse_xyz(const std::string& line, const Eigen::Vector3d& previous) {
  Eigen::Vector3d p = previous;
  static const std::regex word("([XYZ])(-?[0-9.]+)");
  for (auto it = std::sregex_iterator(line.begin(), line.end(), word); it != std::sregex_iterator();
       ++it) {
    p[(*it)[1].str()[0] - 'X'] = std::stod((*it)[2].str());
  }
  return p;
}

TEST(GrblGcode, EveryWaypointIsAMoveAndEverySegmentEndsWithASyncDwell) {
  const ExecutionPlan plan = build_execution_plan(test::test_trajectory(4, 2), plotter_studio());
  const auto lines = plan_gcode(plan);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.front().text, "G21G90G94");
  int completions = 0;
  int previous_segment = -1;
  Eigen::Vector3d at(0, 0, 0);
  std::vector<Eigen::Vector3d> targets;
  for (const auto& l : lines) {
    EXPECT_LE(l.text.size(), kMaxLineChars) << l.text;
    EXPECT_GE(l.segment, previous_segment);
    previous_segment = l.segment;
    if (l.completes_segment) {
      EXPECT_EQ(l.text.rfind("G4P", 0), 0u) << l.text;  // only a dwell answers after motion
      EXPECT_EQ(l.segment, completions);
      ++completions;
    }
    if (l.text.rfind("G53G", 0) == 0) {
      at = parse_xyz(l.text, at);
      targets.push_back(at);
    }
  }
  EXPECT_EQ(completions, static_cast<int>(plan.segments.size()));
  // Every planned waypoint is the end of a G-code move, in order.
  std::size_t k = 0;
  for (const auto& seg : plan.segments) {
    for (const auto& w : seg.waypoints) {
      while (k < targets.size() && (targets[k] - w.position_mm).norm() > 1e-3)
        ++k;
      ASSERT_LT(k, targets.size()) << "waypoint " << w.position_mm.transpose() << " not reached";
    }
  }
}

TEST(GrblGcode, FeedsComeFromThePlanAndRapidsRiseBeforeTheyCross) {
  const ExecutionPlan plan =
      build_execution_plan(test::test_trajectory(1, 1, 8, 60.0), plotter_studio());
  const auto lines = plan_gcode(plan, {}, 0, Eigen::Vector3d(-10.0, -10.0, -70.0));
  // The first move starts low: it rises to the pot's approach height before crossing.
  ASSERT_GE(lines.size(), 3u);
  EXPECT_EQ(lines[1].text, "G53G0Z-25");
  EXPECT_EQ(lines[2].text, "G53G0X-25Y-40");
  bool paint_feed = false;
  for (const auto& l : lines)
    paint_feed = paint_feed || l.text.find("F3600") != std::string::npos;  // 60 mm/s
  EXPECT_TRUE(paint_feed);
  // The rapid back to the canvas stays high and only then descends... as one straight G1 down.
  bool descent = false;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    if (lines[i - 1].text == "G53G0X-330Y-60" && lines[i].text.rfind("G53G1X-330Y-60Z", 0) == 0)
      descent = true;
  }
  EXPECT_TRUE(descent);
}

TEST(GrblGcode, ALineTooLongForGrblIsRefused) {
  ExecutionPlan plan;
  Segment s;
  Waypoint w;
  w.position_mm = Eigen::Vector3d(-1e80, 0, 0);
  s.waypoints = {w};
  plan.segments.push_back(s);
  EXPECT_THROW((void)plan_gcode(plan), std::invalid_argument);
}

TEST(GrblGcode, TravelLimitsFromSettingsAndTheFirstPointOutsideIsNamed) {
  Settings settings;
  settings.values = {{130, 400.0}, {131, 300.0}, {132, 80.0}};
  const TravelLimits limits = travel_limits(settings);
  EXPECT_DOUBLE_EQ(limits.min_mm.x(), -400.0);
  EXPECT_DOUBLE_EQ(limits.max_mm.z(), 0.0);
  const ExecutionPlan plan = build_execution_plan(test::test_trajectory(2, 1), plotter_studio());
  EXPECT_EQ(check_travel(plan, limits), "");
  settings.values[132] = 55.0;  // the canvas at Z=-60 is deeper than the Z travel
  const std::string problem = check_travel(plan, travel_limits(settings));
  EXPECT_NE(problem.find("outside the machine's Z travel [-55.000, 0.000] ($132)"),
            std::string::npos)
      << problem;
  const TravelLimits positive = travel_limits(settings, true);
  EXPECT_DOUBLE_EQ(positive.max_mm.x(), 400.0);
  settings.values.erase(131);
  EXPECT_THROW((void)travel_limits(settings), std::invalid_argument);
}

}  // namespace
}  // namespace easel::robot::grbl
