// Studio files: the strict schema, validation against the arm's reach, and what the execution plan
// does with the parts of a studio that only a real arm has (drying pad, the canvas's size).

#include "easel/robot/studio_config.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <limits>

#include "../test_scenes.hpp"
#include "easel/robot/execution_plan.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::robot {
namespace {

using nlohmann::json;

/// A flat 300 x 200 mm canvas in front of the arm, pots to its left, water and pad to its right.
json studio_json() {
  return json::parse(R"({
    "version": 1,
    "canvas": {"corners_mm": {"top_left": [350, -150, 20], "top_right": [350, 150, 20],
                              "bottom_left": [550, -150, 20]}},
    "brush_tip_mm": [0, 0, 180],
    "paint_pots_mm": [[250, 250, 40], [300, 250, 40]],
    "water_mm": [250, -250, 40],
    "dry_mm": [200, -250, 30],
    "dip_depth_mm": 12,
    "reach_mm": 850
  })");
}

std::string error_of(const json& j) {
  try {
    (void)studio_from_json(j);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

TEST(StudioConfig, CornersGiveTheCanvasFrameAndSize) {
  const StudioConfig c = studio_from_json(studio_json());
  EXPECT_NEAR(c.layout.canvas_width_mm, 300.0, 1e-9);
  EXPECT_NEAR(c.layout.canvas_height_mm, 200.0, 1e-9);
  EXPECT_TRUE(c.layout.canvas.to_base(300.0, 200.0, 0.0).isApprox(Eigen::Vector3d(550, 150, 20)));
  // A planned point 5 mm above the canvas is 5 mm up in the base frame.
  EXPECT_NEAR(c.layout.canvas.to_base(0.0, 0.0, 5.0).z(), 25.0, 1e-9);
  EXPECT_EQ(c.layout.paint_pots_mm.size(), 2U);
  ASSERT_TRUE(c.layout.water_mm && c.layout.dry_mm);
  EXPECT_EQ(*c.layout.dry_mm, Eigen::Vector3d(200, -250, 30));
  EXPECT_EQ(c.layout.dip_depth_mm, 12.0);
  EXPECT_EQ(c.layout.container_clearance_mm, StudioLayout{}.container_clearance_mm);
  EXPECT_EQ(c.layout.brush.offset_mm, Eigen::Vector3d(0, 0, 180));
}

TEST(StudioConfig, RoundTripsThroughJsonInBothCanvasForms) {
  const StudioConfig a = studio_from_json(studio_json());
  const StudioConfig b = studio_from_json(studio_to_json(a));
  ASSERT_TRUE(b.corners);
  EXPECT_EQ(b.corners->top_right_mm, a.corners->top_right_mm);
  EXPECT_TRUE(b.layout.container_axes.isApprox(a.layout.container_axes, 1e-12));

  // The computed-frame form: origin + rotation vector + size, as written without corners.
  StudioConfig framed = studio_from_json(studio_to_json(a));
  framed.corners.reset();
  framed.layout.canvas = test::test_studio().canvas;  // a tilted frame
  const json j = studio_to_json(framed);
  EXPECT_TRUE(j["canvas"].contains("rotation_vector"));
  const StudioConfig c = studio_from_json(j);
  EXPECT_FALSE(c.corners);
  EXPECT_TRUE(c.layout.canvas.axes.isApprox(framed.layout.canvas.axes, 1e-9));
  EXPECT_TRUE(c.layout.canvas.origin_mm.isApprox(framed.layout.canvas.origin_mm));
  EXPECT_EQ(c.layout.canvas_width_mm, 300.0);
}

TEST(StudioConfig, UnknownKeysAndWrongTypesNameTheField) {
  json j = studio_json();
  j["water_cup_mm"] = {1, 2, 3};
  EXPECT_NE(error_of(j).find("water_cup_mm: unknown key"), std::string::npos) << error_of(j);

  j = studio_json();
  j["canvas"]["corners_mm"]["top_middle"] = {1, 2, 3};
  EXPECT_NE(error_of(j).find("canvas.corners_mm.top_middle: unknown key"), std::string::npos);

  j = studio_json();
  j["dip_depth_mm"] = "12";
  EXPECT_NE(error_of(j).find("dip_depth_mm: must be a number"), std::string::npos);

  j = studio_json();
  j["wash_repeats"] = 1.5;
  EXPECT_NE(error_of(j).find("wash_repeats: must be an integer"), std::string::npos);

  j = studio_json();
  j["paint_pots_mm"][1] = {300, 250};
  EXPECT_NE(error_of(j).find("paint_pots_mm[1]: must be an array of 3 numbers"), std::string::npos);

  j = studio_json();
  j["canvas"]["corners_mm"]["bottom_left"][2] = nullptr;
  EXPECT_NE(error_of(j).find("canvas.corners_mm.bottom_left[2]: must be a number"),
            std::string::npos);

  j = studio_json();
  j.erase("version");
  EXPECT_NE(error_of(j).find("version: missing"), std::string::npos);
  j["version"] = 2;
  EXPECT_NE(error_of(j).find("version: 2 is not supported"), std::string::npos);

  j = studio_json();
  j.erase("canvas");
  EXPECT_NE(error_of(j).find("canvas: missing"), std::string::npos);

  j = studio_json();
  j["canvas"]["width_mm"] = 300;
  EXPECT_NE(error_of(j).find("measured from corners_mm"), std::string::npos);

  j = studio_json();
  j["canvas"] = {{"origin_mm", {350, -150, 20}}, {"rotation_vector", {3.14159, 0, 0}}};
  EXPECT_NE(error_of(j).find("canvas.width_mm: missing"), std::string::npos);
}

TEST(StudioConfig, ValidationNamesWhatTheArmCannotDo) {
  json j = studio_json();
  j["paint_pots_mm"][1] = {900, 250, 40};
  std::string e = error_of(j);
  EXPECT_NE(e.find("paint_pots_mm[1]"), std::string::npos) << e;
  EXPECT_NE(e.find("beyond reach_mm 850"), std::string::npos) << e;

  // The bottom-right corner (computed, not touched) is out of a UR3e's reach.
  j = studio_json();
  j["canvas"]["corners_mm"] = {{"top_left", {350, -100, 20}},
                               {"top_right", {350, 200, 20}},
                               {"bottom_left", {550, -100, 20}}};
  j["reach_mm"] = 570;  // bottom-left is 559 mm away, bottom-right 586 mm
  e = error_of(j);
  EXPECT_NE(e.find("canvas.corners_mm (bottom-right corner)"), std::string::npos) << e;

  j = studio_json();
  j["water_mm"] = {450, 0, 25};  // in the middle of the canvas
  EXPECT_NE(error_of(j).find("water_mm: (450.0, 0.0, 25.0) mm lies on the canvas"),
            std::string::npos)
      << error_of(j);

  j = studio_json();
  std::swap(j["canvas"]["corners_mm"]["top_right"], j["canvas"]["corners_mm"]["bottom_left"]);
  EXPECT_NE(error_of(j).find("swapped"), std::string::npos) << error_of(j);

  j = studio_json();
  j["canvas"]["corners_mm"]["top_right"] = {350, -145, 20};
  e = error_of(j);
  EXPECT_NE(e.find("canvas.corners_mm"), std::string::npos) << e;
  EXPECT_NE(e.find("top_right is only 5"), std::string::npos) << e;

  j = studio_json();
  j["dip_depth_mm"] = 0;
  EXPECT_NE(error_of(j).find("dip_depth_mm: must be > 0"), std::string::npos);
  j = studio_json();
  j["container_speed_mm_s"] = 400;
  EXPECT_NE(error_of(j).find("container_speed_mm_s: must not exceed"), std::string::npos);
  j = studio_json();
  j["dip_depth_mm"] = std::numeric_limits<double>::infinity();
  EXPECT_NE(error_of(j).find("dip_depth_mm: must be finite"), std::string::npos) << error_of(j);
}

TEST(StudioConfig, FilesNameThemselvesInErrors) {
  easel::testing::ScratchDir tmp;
  const auto path = tmp / "studio.json";
  std::ofstream(path) << "{\"version\": 1, ";
  try {
    (void)load_studio_file(path);
    FAIL() << "truncated file accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("studio.json': not JSON"), std::string::npos);
  }
  save_studio_file(path, studio_from_json(studio_json()));
  EXPECT_EQ(load_studio_file(path).layout.paint_pots_mm.size(), 2U);
  EXPECT_THROW((void)load_studio_file(tmp / "missing.json"), std::invalid_argument);
}

// The plotter's studio suits a brush that cannot turn (GrblDriver and the simulated gantry ask the
// same question); a canvas tilted 10 degrees on the bed, or containers approached sideways, do not.
TEST(StudioConfig, AFixedBrushNeedsTheCanvasAndContainersAlongIt) {
  const auto plotter = easel::testing::source_dir() / "assets/grbl/plotter-studio.json";
  StudioLayout layout = load_studio_file(plotter).layout;
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  EXPECT_EQ(fixed_brush_problem(layout, down), "");
  EXPECT_NE(fixed_brush_problem(layout, Eigen::Vector3d::UnitX()), "") << "a brush along +X";

  const Eigen::Matrix3d tilt =
      Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  StudioLayout tilted = layout;
  tilted.canvas.axes = tilt * layout.canvas.axes;
  const std::string canvas = fixed_brush_problem(tilted, down);
  EXPECT_NE(canvas.find("canvas normal (into the canvas) is not within 8 degrees"),
            std::string::npos)
      << canvas;
  EXPECT_NE(canvas.find("[0.00, 0.00, -1.00]"), std::string::npos) << canvas;
  tilted.canvas.axes =
      Eigen::AngleAxisd(7.0 * M_PI / 180.0, Eigen::Vector3d::UnitX()) * layout.canvas.axes;
  EXPECT_EQ(fixed_brush_problem(tilted, down), "") << "7 degrees is within the tolerance";

  StudioLayout sideways = layout;
  sideways.container_axes = tilt * layout.container_axes;
  EXPECT_NE(fixed_brush_problem(sideways, down).find("container_rotation_vector"),
            std::string::npos);
}

TEST(StudioPlan, WashBlotsOnThePadAndNeedsWater) {
  StudioConfig c = studio_from_json(studio_json());
  const planning::Trajectory t = test::test_trajectory(4, 2);
  const ExecutionPlan plan = build_execution_plan(t, c.layout);
  const Segment* wash = nullptr;
  for (const auto& s : plan.segments) {
    if (s.kind == planning::MotionKind::wash) wash = &s;
  }
  ASSERT_NE(wash, nullptr);
  const Eigen::Vector3d pressed = *c.layout.dry_mm + Eigen::Vector3d(0, 0, -c.layout.dry_press_mm);
  bool blotted = false;
  for (const auto& w : wash->waypoints)
    blotted = blotted || (w.position_mm - pressed).norm() < 1e-9;
  EXPECT_TRUE(blotted);
  EXPECT_TRUE(wash->waypoints.back().position_mm.isApprox(
      *c.layout.dry_mm + Eigen::Vector3d(0, 0, c.layout.container_clearance_mm)));

  c.layout.water_mm.reset();
  try {
    (void)build_execution_plan(t, c.layout);
    FAIL() << "wash without water accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("(wash): the studio has no water cup"), std::string::npos);
  }
}

TEST(StudioPlan, TrajectoriesForAnotherCanvasAreRefused) {
  const StudioConfig c = studio_from_json(studio_json());
  planning::Trajectory t = test::test_trajectory(4, 2);
  t.canvas_width_mm = 400.0;
  try {
    (void)build_execution_plan(t, c.layout);
    FAIL() << "a 400 mm plan on a 300 mm canvas accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("the studio's canvas is 300"), std::string::npos);
  }
  t = test::test_trajectory(4, 2);
  for (auto& m : t.motions) {
    if (m.kind == planning::MotionKind::paint && m.stroke == 2) m.points[3].x_mm = 310.0;
  }
  try {
    (void)build_execution_plan(t, c.layout);
    FAIL() << "paint off the canvas accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("off the studio's canvas"), std::string::npos);
  }
}

}  // namespace
}  // namespace easel::robot
