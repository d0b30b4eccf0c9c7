// The recorder fed by a real Studio run through recorder_callbacks.
#include <gtest/gtest.h>

#include "easel/sim/recording.hpp"
#include "glb_reader.hpp"
#include "test_trajectories.hpp"

namespace easel::sim {
namespace {

TEST(RecordingStudio, CallbacksRecordEveryExecutedStrokeAndTheArmMotion) {
  Studio studio = Studio::from_scene_file(test::default_scene_file());
  const planning::Trajectory plan = test::stroke_grid(400.0, 300.0, 1, 3, 40.0);
  SessionRecorder recorder(studio.scene(), studio.arm());
  int forwarded_states = 0;
  int forwarded_motions = 0;
  ExecutionCallbacks mine;
  mine.on_state = [&](const StudioState&) { ++forwarded_states; };
  mine.on_motion_done = [&](int, const MotionTrace&) { ++forwarded_motions; };
  const ExecutionReport report = studio.execute(plan, recorder_callbacks(recorder, plan, {}, mine));
  recorder.set_canvas_image(studio.canvas_image());

  ASSERT_EQ(report.strokes_executed, 3);
  EXPECT_EQ(recorder.stroke_count(), report.strokes_executed);
  EXPECT_EQ(forwarded_states, recorder.state_count()) << "the caller's callbacks still run";
  EXPECT_EQ(forwarded_motions, static_cast<int>(plan.motions.size()));
  const Eigen::Vector3d pot0 = studio.scene().pot_for(0).rgb;
  for (int i = 0; i < recorder.stroke_count(); ++i) {
    const RecordedStroke& s = recorder.strokes()[static_cast<std::size_t>(i)];
    EXPECT_EQ(s.planned_stroke, i);
    EXPECT_EQ(s.rgb, pot0);
    // A footprint a little wider than the 1 mm tip, as pressed 1 mm in.
    EXPECT_GT(s.width_mm, 2.0);
    EXPECT_LT(s.width_mm, 16.0);
    // The contact path runs along the planned 40 mm stroke.
    const auto& planned = plan.motions[static_cast<std::size_t>(4 * i + 3)].points;
    EXPECT_NEAR(s.path_mm.front().x_mm, planned.front().x_mm, 2.0);
    EXPECT_NEAR(s.path_mm.back().x_mm, planned.back().x_mm, 2.0);
    if (i > 0) {
      EXPECT_GT(s.time_s, recorder.strokes()[static_cast<std::size_t>(i - 1)].time_s);
    }
  }
  EXPECT_NEAR(recorder.duration_s(), report.sim_time_s, 0.2);

  const easel::testing::ScratchDir dir("easel-recording");
  recorder.write_glb(dir / "recording.glb");
  const test::Glb g = test::parse_glb(test::read_bytes(dir / "recording.glb"));
  EXPECT_EQ(g.json["asset"]["extras"]["easel"]["strokes_executed"], 3);
  // The tool link's last key is where the studio left the arm.
  const int flange = g.node_named("link_flange_link");
  ASSERT_GE(flange, 0);
  EXPECT_GE(g.floats(g.channel(flange, "rotation").input).back(),
            static_cast<float>(report.sim_time_s - 0.2));

  const int rc = test::run_gltf_validator(dir / "recording.glb", dir / "report.json");
  if (rc == 77) GTEST_SKIP() << "glTF validator not installed (scripts/install-deps)";
  EXPECT_EQ(rc, 0) << test::read_text(dir / "report.json");
}

TEST(RecordingStudio, BadPaletteIsAClearError) {
  const Scene scene = load_scene(test::default_scene_file());
  const Arm arm = load_arm(scene);
  SessionRecorder recorder(scene, arm);
  const planning::Trajectory plan;
  EXPECT_THROW((void)recorder_callbacks(recorder, plan, {Eigen::Vector3d(2.0, 0.0, 0.0)}),
               std::invalid_argument);
}

}  // namespace
}  // namespace easel::sim
