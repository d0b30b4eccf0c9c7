#include "easel/sim/canvas_camera.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "easel/perception/colour_space.hpp"
#include "easel/sim/sim_arm.hpp"
#include "easel/testing/paint_colour_error.hpp"
#include "test_trajectories.hpp"

namespace easel::sim {
namespace {

#define EASEL_REQUIRE_RENDERER()                                                \
  do {                                                                          \
    const RendererProbe probe = probe_renderer();                               \
    if (!probe.available) GTEST_SKIP() << "no renderer here: " << probe.reason; \
  } while (false)

// A target picture and a canvas that has painted it except for a few regions, both at 2 px/mm.
struct PaintedCanvas {
  cv::Mat target, canvas;
};

PaintedCanvas painted_canvas(const Scene& scene) {
  const int w = static_cast<int>(scene.canvas.width_mm * 2);
  const int h = static_cast<int>(scene.canvas.height_mm * 2);
  PaintedCanvas p;
  p.target = cv::Mat(h, w, CV_8UC3, cv::Scalar(230, 240, 245));
  cv::rectangle(p.target, cv::Rect(60, 40, 300, 220), cv::Scalar(40, 60, 190), -1);
  cv::circle(p.target, {560, 330}, 150, cv::Scalar(170, 110, 30), -1);
  cv::rectangle(p.target, cv::Rect(100, 380, 500, 120), cv::Scalar(40, 150, 70), -1);
  p.canvas = p.target.clone();
  // Unpainted (paper) patches of different sizes: what the feedback loop must find.
  cv::Mat paper(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const std::vector<cv::Rect> holes{{90, 60, 80, 70},   {250, 150, 40, 60},  {500, 280, 90, 50},
                                    {620, 380, 60, 60}, {150, 400, 120, 40}, {700, 60, 50, 120}};
  for (const auto& r : holes)
    paper(r).copyTo(p.canvas(r));
  return p;
}

TEST(CanvasCamera, MarkersLocateTheCanvasWithinAMillimetreAndHalfADegree) {
  EASEL_REQUIRE_RENDERER();
  const Scene scene = load_scene(test::default_scene_file());
  const PaintedCanvas p = painted_canvas(scene);
  for (const double tilt : {0.0, 30.0}) {
    CanvasCamera cam(scene, {640, 480, 0.9, tilt, 0.9});
    const CanvasCamera::View v = cam.sense(p.canvas, 2.0);
    ASSERT_TRUE(v.location.pose.has_value());
    const CanvasLocalisationError e = canvas_localisation_error(scene, cam.camera(), v.location);
    EXPECT_LE(e.corner_mm, 1.0) << "tilt " << tilt;
    EXPECT_LE(e.corner_3d_mm, 1.0) << "tilt " << tilt;
    EXPECT_LE(e.angle_deg, 0.5) << "tilt " << tilt;
    EXPECT_EQ(v.rectified.size(), p.canvas.size());
    EXPECT_GT(perception::mask_iou(perception::missing_paint_mask(p.target, v.rectified),
                                   perception::missing_paint_mask(p.target, p.canvas)),
              0.9);
  }
}

TEST(CanvasCamera, ObliqueNoisyColourShiftedPhotoGivesTheTrueResidualMap) {
  EASEL_REQUIRE_RENDERER();
  const Scene scene = load_scene(test::default_scene_file());
  const PaintedCanvas p = painted_canvas(scene);
  CanvasCamera cam(scene, {640, 480, 0.9, 45.0, 0.9});
  RenderResult photo = cam.photograph(p.canvas);
  // A warm colour cast and sensor noise.
  cv::Mat f;
  photo.bgr.convertTo(f, CV_32FC3);
  cv::multiply(f, cv::Scalar(0.75, 0.9, 1.05), f);
  cv::add(f, cv::Scalar(10, 0, -8), f);
  cv::Mat noise(f.size(), CV_32FC3);
  cv::setRNGSeed(11);
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(5.0));
  f += noise;
  cv::Mat image;
  f.convertTo(image, CV_8UC3);

  perception::CanvasLocateOptions locate;
  locate.layout = cam.layout();
  const auto loc = perception::locate_canvas(image, locate, camera_model(cam.camera()));
  const CanvasLocalisationError e = canvas_localisation_error(scene, cam.camera(), loc);
  EXPECT_LE(e.corner_mm, 1.0);
  EXPECT_LE(e.angle_deg, 0.5);
  const cv::Mat rectified = perception::rectify_canvas(image, loc, cam.layout(), {2.0, true});
  const cv::Mat truth = perception::missing_paint_mask(p.target, p.canvas);
  ASSERT_GT(cv::countNonZero(truth), 10000);
  EXPECT_GE(perception::mask_iou(perception::missing_paint_mask(p.target, rectified), truth), 0.9);
  // Without the photometric correction the cast alone looks like missing paint.
  const cv::Mat raw = perception::rectify_canvas(image, loc, cam.layout(), {2.0, false});
  EXPECT_LT(perception::mask_iou(perception::missing_paint_mask(p.target, raw), truth), 0.9);
}

TEST(CanvasCamera, TheBlankCanvasFlatFieldGivesThePaintsTheirTrueColours) {
  EASEL_REQUIRE_RENDERER();
  const Scene scene = load_scene(test::default_scene_file());
  const PaintedCanvas p = painted_canvas(scene);
  CanvasCameraOptions o;
  o.flat_field = false;
  CanvasCamera markers_only(scene, o);
  o.flat_field = true;
  CanvasCamera flat(scene, o);
  const double before =
      easel::testing::paint_colour_error(markers_only.sense(p.canvas, 2.0).rectified, p.canvas, 3);
  const double after =
      easel::testing::paint_colour_error(flat.sense(p.canvas, 2.0).rectified, p.canvas, 3);
  std::printf("canvas camera, mean ΔE76 of the paints: markers only %.2f, flat field %.2f\n",
              before, after);
  EXPECT_LT(after, 0.5);
  EXPECT_LT(after, 0.5 * before) << "the headlight's fall-off is not bilinear between markers";
}

TEST(CanvasCamera, APhotoWithoutMarkersIsAClearError) {
  EASEL_REQUIRE_RENDERER();
  const Scene scene = load_scene(test::default_scene_file());
  CanvasCamera cam(scene, {640, 480, 0.9, 20.0, 0.9});
  const cv::Mat blank(600, 800, CV_8UC3, cv::Scalar::all(255));
  // Hide every mesh the dressing added after the studio props: the four tiles are the last ones.
  for (int h = cam.renderer().mesh_count() - 4; h < cam.renderer().mesh_count(); ++h)
    cam.renderer().set_visible(h, false);
  EXPECT_THAT([&] { (void)cam.sense(blank, 2.0); },
              ::testing::ThrowsMessage<perception::CanvasNotFound>(
                  ::testing::HasSubstr("markers not found: id 0 (top-left), 1 (top-right)")));
}

TEST(CanvasCamera, SimArmSensesThroughTheCameraOrTheTruth) {
  EASEL_REQUIRE_RENDERER();
  SimArmOptions options;
  options.canvas_camera = {640, 480, 0.9, 20.0, 0.9};
  SimArm arm(load_scene(test::default_scene_file()), options);
  const cv::Mat seen = arm.sense_canvas();
  const cv::Mat truth = arm.canvas_truth();
  ASSERT_EQ(seen.size(), truth.size());
  EXPECT_THAT(arm.canvas_sensing_source(), ::testing::HasSubstr("ArUco"));
  // A blank canvas comes back as paper (the photometric correction maps the markers' white).
  EXPECT_GT(cv::mean(seen)[0], 245.0);
  EXPECT_GT(cv::mean(seen)[2], 245.0);
  options.canvas_sensing = CanvasSensing::truth;
  SimArm blind(load_scene(test::default_scene_file()), options);
  EXPECT_EQ(cv::norm(blind.sense_canvas(), truth, cv::NORM_INF), 0.0);
  EXPECT_THAT(blind.canvas_sensing_source(), ::testing::HasSubstr("truth"));
}

}  // namespace
}  // namespace easel::sim

namespace easel::sim {
namespace {

TEST(CanvasCamera, TexturedMeshBadInputIsAClearError) {
  EASEL_REQUIRE_RENDERER();
  Renderer r;
  TriangleMesh quad;
  quad.vertices = {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}};
  quad.triangles = {{0, 1, 2}};
  const cv::Mat image(4, 4, CV_8UC3, cv::Scalar(0, 0, 255));
  EXPECT_THAT(
      [&] {
        (void)r.add_textured_mesh(quad, {{0, 0}}, image, 1);
      },
      ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("uv")));
  const int flat = r.add_mesh(quad, {0.5, 0.5, 0.5}, 2);
  EXPECT_THROW(r.set_texture(flat, image), std::invalid_argument);
  const int textured = r.add_textured_mesh(quad, {{0, 0}, {1, 0}, {1, 1}}, image, 3);
  EXPECT_THROW(r.set_texture(textured, cv::Mat(4, 4, CV_8UC1)), std::invalid_argument);
}

}  // namespace
}  // namespace easel::sim
