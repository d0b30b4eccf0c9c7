#include "easel/sim/object_scene.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "easel/testing/test_support.hpp"

namespace easel::sim {
namespace {

#define EASEL_REQUIRE_RENDERER()                       \
  static const RendererProbe probe = probe_renderer(); \
  if (!probe.available) GTEST_SKIP() << "no renderer here: " << probe.reason

// Background components that do not touch the image border: holes in the object's silhouette.
int enclosed_background_pixels(const cv::Mat& mask) {
  cv::Mat labels;
  const int n = cv::connectedComponents(mask == 0, labels, 4);
  int total = 0;
  for (int k = 1; k < n; ++k) {
    const cv::Mat c = labels == k;
    const cv::Rect b = cv::boundingRect(c);
    if (b.x > 0 && b.y > 0 && b.br().x < mask.cols && b.br().y < mask.rows)
      total += cv::countNonZero(c);
  }
  return total;
}

TEST(ObjectScene, NamesRoundTripAndUnknownNamesListTheKnownOnes) {
  ASSERT_GE(all_scene_objects().size(), 5U);
  for (const auto o : all_scene_objects()) {
    EXPECT_EQ(parse_scene_object(scene_object_name(o)), o);
    EXPECT_FALSE(scene_object_description(o).empty());
  }
  try {
    (void)parse_scene_object("teapot");
    FAIL() << "teapot is not an object";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("teapot"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("mug"), std::string::npos);
  }
}

TEST(ObjectScene, BadOptionsNameTheField) {
  const auto expect_field = [](ObjectSceneOptions o, const std::string& field) {
    try {
      validate(o);
      FAIL() << field << " should be refused";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  ObjectSceneOptions o;
  o.supersample = 0;
  expect_field(o, "supersample");
  o = {};
  o.wall_distance_m = o.object_distance_m;
  expect_field(o, "wall_distance_m");
  o = {};
  o.baseline_m = -0.06;
  expect_field(o, "baseline_m");
  o = {};
  o.noise_sigma = std::nan("");
  expect_field(o, "noise_sigma");
  EXPECT_NO_THROW(validate(ObjectSceneOptions{}));
}

TEST(ObjectScene, EveryObjectStandsWhollyInViewAndTheMaskIsWhereTheImagesDiffer) {
  EASEL_REQUIRE_RENDERER();
  Renderer renderer;
  for (const auto object : all_scene_objects()) {
    SCOPED_TRACE(scene_object_name(object));
    ObjectSceneOptions o;
    o.object = object;
    o.supersample = 1;
    o.noise_sigma = 0.0;  // so "unchanged" means identical
    const ObjectScene s = render_object_scene(renderer, o);
    ASSERT_EQ(s.left.size(), cv::Size(640, 480));
    ASSERT_EQ(s.mask_gt.type(), CV_8UC1);
    const int area = cv::countNonZero(s.mask_gt);
    EXPECT_GT(area, 5000);
    EXPECT_LT(area, 60000);
    const cv::Rect box = cv::boundingRect(s.mask_gt);
    EXPECT_GT(box.x, 0);
    EXPECT_GT(box.y, 0);
    EXPECT_LT(box.br().x, 640);
    EXPECT_LT(box.br().y, 480);

    cv::Mat diff;
    cv::absdiff(s.left, s.background_left, diff);
    cv::Mat changed;
    cv::cvtColor(diff, changed, cv::COLOR_BGR2GRAY);
    changed = changed > 0;
    cv::Mat near_object;
    cv::dilate(s.mask_gt, near_object, cv::Mat(), {-1, -1}, 2);
    // Away from the object the two renders are the same scene; on it they are not.
    EXPECT_EQ(cv::countNonZero(changed & ~near_object), 0);
    cv::Mat inside;
    cv::erode(s.mask_gt, inside, cv::Mat(), {-1, -1}, 2);
    EXPECT_GT(cv::countNonZero(changed & inside), 0.9 * cv::countNonZero(inside));

    // The object is nearer than the wall: it moves left in the right view by its disparity,
    // f·B/z ≈ 52 px at the axis, so its left edge does too.
    cv::Mat right_diff;
    cv::absdiff(s.right, s.background_right, right_diff);
    cv::cvtColor(right_diff, right_diff, cv::COLOR_BGR2GRAY);
    const cv::Rect right_box = cv::boundingRect(right_diff > 0);
    EXPECT_NEAR(box.x - right_box.x, 52.0, 8.0);
  }
}

TEST(ObjectScene, TheMugsHandleHasAHoleThatShowsTheBackground) {
  EASEL_REQUIRE_RENDERER();
  Renderer renderer;
  ObjectSceneOptions o;
  o.object = SceneObject::mug;
  o.supersample = 1;
  EXPECT_GT(enclosed_background_pixels(render_object_scene(renderer, o).mask_gt), 300);
  o.object = SceneObject::ball;
  EXPECT_EQ(enclosed_background_pixels(render_object_scene(renderer, o).mask_gt), 0);
}

TEST(ObjectScene, TheSameSeedGivesTheSameImagesAndAnotherSeedOthers) {
  EASEL_REQUIRE_RENDERER();
  Renderer renderer;
  ObjectSceneOptions o;
  o.supersample = 1;
  const ObjectScene a = render_object_scene(renderer, o);
  const ObjectScene b = render_object_scene(renderer, o);
  EXPECT_EQ(cv::norm(a.left, b.left, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.background_right, b.background_right, cv::NORM_INF), 0.0);
  o.seed += 1;
  const ObjectScene c = render_object_scene(renderer, o);
  EXPECT_GT(cv::norm(a.left, c.left, cv::NORM_L1) / a.left.total(), 1.0);
  EXPECT_EQ(cv::countNonZero(a.mask_gt != c.mask_gt), 0) << "the seed changes textures only";
}

TEST(ObjectScene, WrittenFilesReadBackAsTheSampleFormat) {
  EASEL_REQUIRE_RENDERER();
  Renderer renderer;
  ObjectSceneOptions o;
  o.supersample = 1;
  const ObjectScene s = render_object_scene(renderer, o);
  const testing::ScratchDir dir;
  write_object_scene(s, dir.path());
  for (const char* f : {"left.jpg", "right.jpg", "background_left.jpg", "background_right.jpg",
                        "mask_gt.png", "stereo.yml"})
    EXPECT_TRUE(std::filesystem::is_regular_file(dir.path() / f)) << f;
  const auto c = perception::read_stereo_calibration(dir.path() / "stereo.yml");
  EXPECT_EQ(c.image_size, cv::Size(640, 480));
  EXPECT_NEAR(c.rectified_focal_length(), 520.0, 1e-6);
  EXPECT_NEAR(c.baseline(), 0.06, 1e-12);
}

}  // namespace
}  // namespace easel::sim
