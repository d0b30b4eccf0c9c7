// The colour model in the canvas feedback: a canvas photographed by a camera with a colour cast,
// compared with its target for missing paint, with and without the model from a chart photo.

#include <gtest/gtest.h>

#include <iostream>
#include <opencv2/imgproc.hpp>

#include "easel/perception/canvas_markers.hpp"
#include "easel/perception/colour_calibration.hpp"
#include "easel/testing/colour_cast.hpp"

namespace easel::perception {
namespace {

// Mid-tone blocks, where a tone curve that is not sRGB's moves colours most.
cv::Mat target_picture(cv::Size size) {
  cv::Mat img(size, CV_8UC3, cv::Scalar(255, 255, 255));
  const int w = size.width / 4;
  const int h = size.height / 3;
  const cv::Scalar colours[] = {{90, 140, 200}, {60, 160, 90},  {170, 110, 150}, {120, 120, 120},
                                {40, 90, 160},  {150, 170, 60}, {100, 60, 130},  {80, 200, 220},
                                {200, 150, 90}, {70, 70, 70},   {140, 200, 140}, {60, 120, 230}};
  for (int i = 0; i < 12; ++i) {
    cv::rectangle(img, cv::Rect((i % 4) * w + 8, (i / 4) * h + 8, w - 16, h - 16), colours[i],
                  cv::FILLED);
  }
  return img;
}

TEST(ColourCanvas, AColourModelImprovesTheMissingPaintMapOfACastPhoto) {
  const testing::ColourCast cast = testing::cool_cast();
  const std::array<cv::Point2f, 4> chart_corners{{{330, 260}, {1000, 300}, {960, 740}, {300, 700}}};
  const ColourCalibration calibration = calibrate_colour(
      testing::photograph(draw_colour_chart(80), {1280, 960}, chart_corners, cast, 1.2, 2.0, 21));

  const CanvasMarkerLayout layout;
  const double s = 2.0;
  const cv::Size canvas_px(static_cast<int>(layout.canvas_width_mm * s),
                           static_cast<int>(layout.canvas_height_mm * s));
  const cv::Mat target = target_picture(canvas_px);
  // The painted canvas lacks three of the twelve blocks (bare paper there).
  cv::Mat painted = target.clone();
  const int w = canvas_px.width / 4;
  const int h = canvas_px.height / 3;
  for (const int i : {1, 6, 11})
    cv::rectangle(painted, cv::Rect((i % 4) * w, (i / 4) * h, w, h), cv::Scalar::all(255),
                  cv::FILLED);

  const PrintableCanvas sheet = draw_canvas_with_markers(layout, s, painted);
  const float sw = static_cast<float>(sheet.bgr.cols);
  const float sh = static_cast<float>(sheet.bgr.rows);
  const float k = 1100.0F / sw;
  const std::array<cv::Point2f, 4> sheet_corners{
      {{90, 70}, {90 + k * sw, 100}, {80 + k * sw, 60 + k * sh}, {100, 50 + k * sh}}};
  const cv::Mat photo =
      testing::photograph(sheet.bgr, {1280, 960}, sheet_corners, cast, 0.8, 2.0, 22);

  const CanvasLocation location = locate_canvas(photo, {});
  RectifyCanvasOptions plain;
  plain.px_per_mm = s;
  RectifyCanvasOptions calibrated = plain;
  calibrated.colour_model = calibration.model;
  const cv::Mat truth = missing_paint_mask(target, painted);
  const double iou_plain =
      mask_iou(missing_paint_mask(target, rectify_canvas(photo, location, layout, plain)), truth);
  const double iou_calibrated = mask_iou(
      missing_paint_mask(target, rectify_canvas(photo, location, layout, calibrated)), truth);
  std::cout << "missing-paint IoU: plain " << iou_plain << ", with the colour model "
            << iou_calibrated << "\n";
  EXPECT_GT(iou_calibrated, 0.85);
  EXPECT_GT(iou_calibrated, iou_plain + 0.1);
}

TEST(ColourCanvas, WithoutPhotometryTheModelIsAppliedToTheRectifiedColours) {
  const CanvasMarkerLayout layout;
  const PrintableCanvas sheet =
      draw_canvas_with_markers(layout, 1.0, target_picture(cv::Size(400, 300)));
  const CanvasLocation location = locate_canvas(sheet.bgr, {});
  ColourModel model;
  model.gamma = 2.0;
  model.matrix = cv::Matx43d(0.9, 0.1, 0.0, 0.05, 0.8, 0.1, 0.0, 0.1, 0.9, 0.02, 0.0, 0.01);
  RectifyCanvasOptions none;
  none.px_per_mm = 1.0;
  none.photometric = false;
  RectifyCanvasOptions with_model = none;
  with_model.colour_model = model;
  cv::Mat diff;
  cv::absdiff(apply_colour_model(rectify_canvas(sheet.bgr, location, layout, none), model),
              rectify_canvas(sheet.bgr, location, layout, with_model), diff);
  EXPECT_LE(cv::norm(diff, cv::NORM_INF), 1.0);
  // And it changes something: the model is not the identity.
  cv::absdiff(rectify_canvas(sheet.bgr, location, layout, none),
              rectify_canvas(sheet.bgr, location, layout, with_model), diff);
  EXPECT_GT(cv::mean(diff)[1], 2.0);
}

}  // namespace
}  // namespace easel::perception
