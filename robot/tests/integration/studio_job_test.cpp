// A job painted through make_driver("ur://…?studio=FILE") on the fake controller: the studio file,
// not code, says where the canvas, pots, water and drying pad are.

#include <gtest/gtest.h>

#include <fstream>

#include "../test_scenes.hpp"
#include "easel/robot/execution_plan.hpp"
#include "easel/robot/make_driver.hpp"
#include "easel/robot/studio_config.hpp"
#include "easel/robot/testing/fake_ur_controller.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::robot {
namespace {

using testing::FakeUrController;

/// A canvas on a slightly tilted board, touched at three corners; two pots, water and a pad.
constexpr const char* kStudio = R"({
  "version": 1,
  "canvas": {"corners_mm": {"top_left": [360, -150, 20], "top_right": [360, 150, 26],
                            "bottom_left": [560, -150, 20]}},
  "brush_tip_mm": [0, 0, 175],
  "paint_pots_mm": [[250, 250, 40], [310, 250, 40]],
  "water_mm": [250, -260, 40],
  "dry_mm": [170, -260, 30],
  "container_clearance_mm": 35,
  "dip_depth_mm": 10,
  "reach_mm": 850
})";

std::string uri_for(const FakeUrController& fake, const std::filesystem::path& studio) {
  const UrPorts p = fake.ports();
  return "ur://127.0.0.1:" + std::to_string(p.dashboard) + "," + std::to_string(p.secondary) + "," +
         std::to_string(p.rtde) + "?studio=" + studio.string();
}

TEST(StudioJob, PaintsWhereTheStudioFileSays) {
  easel::testing::ScratchDir tmp;
  const auto path = tmp / "studio.json";
  std::ofstream(path) << kStudio;
  FakeUrController fake({40.0});
  auto driver = make_driver(uri_for(fake, path));
  ASSERT_TRUE(driver->connect().ok());

  const planning::Trajectory t = test::test_trajectory(6, 2);
  std::vector<int> reported;
  ExecuteCallbacks cb;
  cb.on_stroke_done = [&](const StrokeProgress& p) { reported.push_back(p.stroke); };
  const ExecutionResult r = driver->execute(t, cb);
  ASSERT_TRUE(r.status.ok()) << r.status.message;
  EXPECT_EQ(reported, (std::vector<int>{0, 1, 2, 3, 4, 5}));

  // Every planned waypoint, in the frame the file describes, was reached by the tool.
  const StudioConfig studio = load_studio_file(path);
  const ExecutionPlan plan = build_execution_plan(t, studio.layout);
  const auto executed = fake.path();
  ASSERT_FALSE(executed.empty());
  double worst = 0.0;
  int waypoints = 0;
  for (const auto& seg : plan.segments) {
    for (const auto& w : seg.waypoints) {
      double best = 1e9;
      for (const auto& s : executed)
        best = std::min(best, (s.position_mm - w.position_mm).norm());
      worst = std::max(worst, best);
      ++waypoints;
    }
  }
  std::printf("[figures] studio-file job: %d waypoints, worst miss %.4f mm\n", waypoints, worst);
  EXPECT_LT(worst, 0.1);

  // The brush was pressed into the pad after the wash, and the program used the file's tip.
  const Eigen::Vector3d pad = *studio.layout.dry_mm + Eigen::Vector3d(0, 0, -5.0);
  bool blotted = false;
  for (const auto& m : fake.moves())
    blotted = blotted || (m.target_mm - pad).norm() < 1e-3;
  EXPECT_TRUE(blotted);
  ASSERT_FALSE(fake.programs().empty());
  EXPECT_NE(fake.programs().front().find("set_tcp(p[0.000000,0.000000,0.175000"),
            std::string::npos);
}

TEST(StudioJob, APlanForAnotherCanvasNeverMovesTheArm) {
  easel::testing::ScratchDir tmp;
  const auto path = tmp / "studio.json";
  std::ofstream(path) << kStudio;
  FakeUrController fake({40.0});
  auto driver = make_driver(uri_for(fake, path));
  ASSERT_TRUE(driver->connect().ok());
  planning::Trajectory t = test::test_trajectory(2, 1);
  t.canvas_width_mm = 500.0;
  const ExecutionResult r = driver->execute(t, {});
  EXPECT_EQ(r.status.code, ErrorCode::invalid_goal);
  EXPECT_NE(r.status.message.find("the studio's canvas is 300"), std::string::npos)
      << r.status.message;
  EXPECT_TRUE(fake.programs().empty());
}

}  // namespace
}  // namespace easel::robot
