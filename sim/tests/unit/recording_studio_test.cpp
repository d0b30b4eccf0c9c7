// The recorder fed by a real Studio run through recorder_callbacks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <opencv2/imgproc.hpp>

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

// Three strokes and three dabs (one-point paint motions, as the planner writes them), painted by
// the studio. In the replay every stroke mesh has area, and together they cover what the studio's
// own canvas shows.
planning::Trajectory strokes_and_dabs() {
  planning::Trajectory plan = test::stroke_grid(400.0, 300.0, 1, 3, 40.0);
  int stroke = 3;
  for (const double x : {100.0, 200.0, 300.0}) {
    plan.motions.push_back({planning::MotionKind::travel, {{x, 240.0, 10.0}}, 150.0, -1, -1});
    plan.motions.push_back(
        {planning::MotionKind::approach, {{x, 240.0, 10.0}, {x, 240.0, -1.0}}, 40.0, stroke, 0});
    plan.motions.push_back({planning::MotionKind::paint, {{x, 240.0, -1.0}}, 60.0, stroke, 0});
    plan.motions.push_back(
        {planning::MotionKind::retract, {{x, 240.0, -1.0}, {x, 240.0, 10.0}}, 40.0, stroke, 0});
    ++stroke;
  }
  return plan;
}

TEST(RecordingStudio, StrokeMeshesHaveAreaAndCoverWhatTheCanvasShowsDabsIncluded) {
  // 8 px/mm: at the default 2 a 5 mm stroke is 10 px wide, and its edge pixels alone cost 10 % IoU.
  StudioOptions options;
  options.surface_factory = [](double width_mm, double height_mm) {
    ModelSurfaceOptions surface;
    surface.px_per_mm = 8.0;
    return std::make_unique<ModelPaintSurface>(width_mm, height_mm, surface);
  };
  Studio studio = Studio::from_scene_file(test::default_scene_file(), options);
  const planning::Trajectory plan = strokes_and_dabs();
  SessionRecorder recorder(studio.scene(), studio.arm());
  const ExecutionReport report = studio.execute(plan, recorder_callbacks(recorder, plan));
  ASSERT_EQ(report.strokes_executed, 6);
  ASSERT_EQ(recorder.stroke_count(), 6);

  const cv::Mat canvas = studio.canvas_image();
  const double px_per_mm = canvas.cols / studio.scene().canvas.width_mm;
  cv::Mat diff;
  cv::absdiff(canvas, cv::Scalar(canvas.at<cv::Vec3b>(0, 0)), diff);
  cv::Mat painted;
  cv::transform(diff, painted, cv::Matx13f(1, 1, 1));
  painted = painted > 24;  // the primed canvas is uniform; paint differs by far more

  const test::Glb g = test::parse_glb(recorder.to_glb_bytes());
  cv::Mat meshes = cv::Mat::zeros(canvas.size(), CV_8U);
  for (int i = 0; i < recorder.stroke_count(); ++i) {
    const auto& node =
        g.json["nodes"][static_cast<std::size_t>(g.node_named("stroke_" + std::to_string(i)))];
    const auto& prim = g.json["meshes"][node["mesh"].get<std::size_t>()]["primitives"][0];
    const auto xyz = g.floats(prim["attributes"]["POSITION"].get<int>());
    const auto idx = g.indices(prim["indices"].get<int>());
    ASSERT_FALSE(idx.empty()) << "stroke " << i;
    double area_mm2 = 0.0;
    for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
      std::vector<cv::Point> poly;
      Eigen::Vector3d v[3];
      for (int k = 0; k < 3; ++k) {
        const std::size_t at = 3 * idx[t + static_cast<std::size_t>(k)];
        v[k] = Eigen::Vector3d(xyz[at], xyz[at + 1], xyz[at + 2]) * 1000.0;
        poly.emplace_back(static_cast<int>(std::lround(v[k].x() * px_per_mm)),
                          static_cast<int>(std::lround(v[k].y() * px_per_mm)));
      }
      const double a = 0.5 * (v[1] - v[0]).cross(v[2] - v[0]).norm();
      EXPECT_GT(a, 0.0) << "a zero-area triangle in stroke " << i;
      area_mm2 += a;
      cv::fillConvexPoly(meshes, poly, cv::Scalar(255));
    }
    // At least the disc of its largest measured footprint (a dab is that disc).
    const auto& radii = recorder.strokes()[static_cast<std::size_t>(i)].radius_mm;
    ASSERT_FALSE(radii.empty()) << "the studio measured every footprint";
    const double r = *std::max_element(radii.begin(), radii.end());
    EXPECT_GT(area_mm2, 0.95 * M_PI * r * r) << "stroke " << i << " has no body";
  }
  const double iou =
      static_cast<double>(cv::countNonZero(meshes & painted)) / cv::countNonZero(meshes | painted);
  EXPECT_GE(iou, 0.95) << "the replay's strokes against the studio's canvas";
  std::printf("[figures] replay coverage IoU against the canvas: %.3f\n", iou);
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
