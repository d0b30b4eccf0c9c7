// The studio's default canvas is planning's paint model: a dab leaves exactly what a
// planning::Canvas footprint at the same load leaves.

#include "easel/sim/model_paint_surface.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

namespace easel::sim {
namespace {

TEST(ModelPaintSurface, DepositsLikeThePlanningCanvasAtTheSameLoad) {
  const ModelSurfaceOptions options;  // 2 px per mm
  const cv::Vec3b srgb(200, 60, 40);
  const perception::Lab lab = perception::srgb_to_lab(srgb);
  for (const double load : {1.0, 0.3, 0.1}) {
    ModelPaintSurface surface(50.0, 40.0, options);
    surface.deposit(
        {20.0, 15.0, 4.0, Eigen::Vector3d(200 / 255.0, 60 / 255.0, 40 / 255.0), 0.35, load});
    // The same footprint on a planning canvas whose brush carries the same load: spend the rest
    // with a zero-width drag (no paint), then stamp.
    planning::PaintModelOptions model = options.model;
    model.capacity_mm = 100.0;
    planning::Canvas twin(surface.canvas().size(), 1.0 / options.px_per_mm, model);
    twin.dip(0, lab);
    twin.paint_stroke({{0.0, 0.0}, {(1.0 - load) * model.capacity_mm * options.px_per_mm, 0.0}},
                      0.0);
    ASSERT_NEAR(twin.load(), load, 1e-9);
    twin.stamp({20.0 * options.px_per_mm - 0.5, 15.0 * options.px_per_mm - 0.5},
               4.0 * options.px_per_mm);
    const cv::Mat a = surface.canvas().painted();
    cv::Mat differ;
    cv::bitwise_xor(a, twin.painted(), differ);
    const int covered = cv::countNonZero(a);
    EXPECT_GT(covered, 0);
    EXPECT_EQ(cv::countNonZero(differ), 0) << "load " << load;
    // Full load covers the whole disc (r = 8 px), a dry brush only part of it.
    if (load >= options.model.opaque_load) {
      EXPECT_NEAR(covered, CV_PI * 64.0, 0.1 * CV_PI * 64.0);
    } else {
      const double expected = CV_PI * 64.0 * load / options.model.opaque_load;
      EXPECT_NEAR(covered, expected, 0.25 * expected + 5.0) << "load " << load;
    }
    const cv::Mat bgr = surface.image_bgr8();
    const cv::Vec3b centre = bgr.at<cv::Vec3b>(30, 40);
    if (surface.canvas().painted().at<unsigned char>(30, 40) != 0) {
      EXPECT_NEAR(centre[2], srgb[0], 2);
      EXPECT_NEAR(centre[1], srgb[1], 2);
      EXPECT_NEAR(centre[0], srgb[2], 2);
    }
  }
}

TEST(ModelPaintSurface, RejectsBadSizes) {
  EXPECT_THROW(ModelPaintSurface(0.0, 10.0), std::invalid_argument);
  ModelSurfaceOptions o;
  o.px_per_mm = -1.0;
  EXPECT_THROW(ModelPaintSurface(10.0, 10.0, o), std::invalid_argument);
}

}  // namespace
}  // namespace easel::sim
