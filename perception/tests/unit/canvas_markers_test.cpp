#include "easel/perception/canvas_markers.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <iostream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "easel/perception/colour_space.hpp"
#include "easel/testing/paint_colour_error.hpp"

namespace easel::perception {
namespace {

// A picture with a few coloured blocks, so rectification errors show.
cv::Mat test_picture(const CanvasMarkerLayout& l, double px_per_mm) {
  cv::Mat img(static_cast<int>(std::lround(l.canvas_height_mm * px_per_mm)),
              static_cast<int>(std::lround(l.canvas_width_mm * px_per_mm)), CV_8UC3,
              cv::Scalar(255, 255, 255));
  const auto px = [&](double mm) { return static_cast<int>(std::lround(mm * px_per_mm)); };
  cv::rectangle(img, cv::Rect(px(40), px(30), px(120), px(80)), cv::Scalar(40, 60, 200), -1);
  cv::circle(img, {px(280), px(180)}, px(60), cv::Scalar(180, 120, 30), -1);
  cv::rectangle(img, cv::Rect(px(200), px(40), px(30), px(220)), cv::Scalar(30, 160, 60), -1);
  return img;
}

// A virtual camera looking obliquely at the printed sheet: the sheet (px) → image homography.
struct ObliquePhoto {
  cv::Mat image;
  cv::Matx33d canvas_mm_to_image;
};

ObliquePhoto photograph(const PrintableCanvas& sheet, const CameraModel& cam, double tilt_deg,
                        double distance_mm, const CanvasMarkerLayout& l) {
  const double t = tilt_deg * CV_PI / 180.0;
  // Canvas frame in the camera: rotated about the canvas x axis, centred in front of the camera.
  const cv::Matx33d R(1, 0, 0, 0, std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t));
  const cv::Vec3d centre(l.canvas_width_mm / 2, l.canvas_height_mm / 2, 0.0);
  const cv::Vec3d tvec = cv::Vec3d(0, 0, distance_mm) - R * centre;
  // H maps canvas mm (x, y, 1) to the image: K [r1 r2 t].
  const cv::Matx33d Rt(R(0, 0), R(0, 1), tvec[0], R(1, 0), R(1, 1), tvec[1], R(2, 0), R(2, 1),
                       tvec[2]);
  const cv::Matx33d canvas_to_image = cam.K * Rt;
  // Sheet px → canvas mm: x_mm = (u − origin) / s, pixel centres at integers.
  const double s = sheet.px_per_mm;
  const cv::Matx33d sheet_to_canvas(1 / s, 0, (0.5 - sheet.canvas_origin_px.x) / s, 0, 1 / s,
                                    (0.5 - sheet.canvas_origin_px.y) / s, 0, 0, 1);
  ObliquePhoto out;
  out.canvas_mm_to_image = canvas_to_image;
  cv::warpPerspective(sheet.bgr, out.image, cv::Mat(canvas_to_image * sheet_to_canvas),
                      cv::Size(640, 480), cv::INTER_AREA, cv::BORDER_CONSTANT,
                      cv::Scalar(90, 100, 110));
  return out;
}

cv::Point2d apply(const cv::Matx33d& h, const cv::Point2d& p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
  return {q[0] / q[2], q[1] / q[2]};
}

CameraModel camera() {
  CameraModel c;
  c.K = cv::Matx33d(700, 0, 319.5, 0, 700, 239.5, 0, 0, 1);
  return c;
}

TEST(CanvasMarkers, LayoutPutsMarkersDiagonallyOutsideTheCorners) {
  const CanvasMarkerLayout l;
  const auto tl = l.marker_corners_mm(CanvasCorner::top_left);
  EXPECT_DOUBLE_EQ(tl[2].x, -l.gap_mm);
  EXPECT_DOUBLE_EQ(tl[2].y, -l.gap_mm);
  const auto br = l.marker_corners_mm(CanvasCorner::bottom_right);
  EXPECT_DOUBLE_EQ(br[0].x, l.canvas_width_mm + l.gap_mm);
  EXPECT_DOUBLE_EQ(br[0].y, l.canvas_height_mm + l.gap_mm);
  EXPECT_DOUBLE_EQ(l.tile_mm(CanvasCorner::top_right).width, l.marker_size_mm + 2 * l.margin_mm);
}

TEST(CanvasMarkers, BadLayoutsNameTheField) {
  CanvasMarkerLayout l;
  l.marker_ids = {0, 1, 1, 3};
  EXPECT_THAT([&] { l.validate(); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("used twice")));
  l = {};
  l.marker_ids[2] = 50;
  EXPECT_THAT([&] { l.validate(); }, ::testing::ThrowsMessage<std::invalid_argument>(
                                         ::testing::HasSubstr("marker_ids[2]")));
  l = {};
  l.margin_mm = 20.0;
  EXPECT_THAT([&] { l.validate(); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("margin_mm")));
  l = {};
  l.canvas_width_mm = 0.0;
  EXPECT_THROW(l.validate(), std::invalid_argument);
  EXPECT_THROW((void)draw_marker_tile({}, CanvasCorner::top_left, 0.5), std::invalid_argument);
}

TEST(CanvasMarkers, PrintableSheetHasTheCanvasAndFourDecodableMarkers) {
  const CanvasMarkerLayout l;
  const cv::Mat picture = test_picture(l, 2.0);
  const PrintableCanvas sheet = draw_canvas_with_markers(l, 2.0, picture);
  const double border = l.gap_mm + l.marker_size_mm + l.margin_mm;
  EXPECT_EQ(sheet.bgr.cols, static_cast<int>(std::lround((l.canvas_width_mm + 2 * border) * 2)));
  const cv::Rect canvas(static_cast<int>(sheet.canvas_origin_px.x),
                        static_cast<int>(sheet.canvas_origin_px.y), picture.cols, picture.rows);
  EXPECT_EQ(cv::norm(sheet.bgr(canvas), picture, cv::NORM_INF), 0.0);
  // Head-on at the sheet's own scale: every corner lands on its printed position.
  const CanvasLocation loc = locate_canvas(sheet.bgr, {});
  for (int c = 0; c < 4; ++c) {
    const cv::Point2d expected = sheet.canvas_origin_px - cv::Point2d(0.5, 0.5) +
                                 2.0 * cv::Point2d(c == 1 || c == 2 ? l.canvas_width_mm : 0,
                                                   c >= 2 ? l.canvas_height_mm : 0);
    EXPECT_LT(cv::norm(loc.canvas_corners_px[static_cast<std::size_t>(c)] - expected), 0.5) << c;
  }
}

TEST(CanvasMarkers, ObliqueNoisyColourShiftedPhotoLocatesWithinAMillimetreAndRectifies) {
  const CanvasMarkerLayout l;
  const cv::Mat picture = test_picture(l, 3.0);
  const PrintableCanvas sheet = draw_canvas_with_markers(l, 3.0, picture);
  const CameraModel cam = camera();
  const ObliquePhoto photo = photograph(sheet, cam, 35.0, 850.0, l);
  // Colour cast (per-channel gain and offset) and Gaussian noise.
  cv::Mat shifted;
  photo.image.convertTo(shifted, CV_32FC3);
  cv::multiply(shifted, cv::Scalar(0.8, 0.92, 0.7), shifted);
  cv::add(shifted, cv::Scalar(12, -4, 20), shifted);
  cv::Mat noise(shifted.size(), CV_32FC3);
  cv::setRNGSeed(7);
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(4.0));
  shifted += noise;
  cv::Mat image;
  shifted.convertTo(image, CV_8UC3);

  const CanvasLocation loc = locate_canvas(image, {}, cam);
  double worst_mm = 0.0;
  for (int c = 0; c < 4; ++c) {
    const cv::Point2d corner(c == 1 || c == 2 ? l.canvas_width_mm : 0,
                             c >= 2 ? l.canvas_height_mm : 0);
    const cv::Point2d truth_px = apply(photo.canvas_mm_to_image, corner);
    worst_mm = std::max(worst_mm, cv::norm(apply(loc.image_to_canvas, truth_px) - corner));
  }
  EXPECT_LT(worst_mm, 1.0);
  ASSERT_TRUE(loc.pose.has_value());
  const double t = 35.0 * CV_PI / 180.0;
  const cv::Matx33d R(1, 0, 0, 0, std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t));
  cv::Vec3d angle;
  cv::Rodrigues(cv::Mat(R.t() * loc.pose->R_camera_canvas), angle);
  EXPECT_LT(cv::norm(angle) * 180.0 / CV_PI, 0.5);

  const cv::Mat rectified = rectify_canvas(image, loc, l, {2.0, true});
  ASSERT_EQ(rectified.size(), cv::Size(800, 600));
  cv::Mat expected;
  cv::resize(picture, expected, rectified.size(), 0, 0, cv::INTER_AREA);
  cv::Mat diff;
  cv::absdiff(rectified, expected, diff);
  // Away from edges (the photo has about 0.7 px per mm), colours come back within a few levels.
  cv::Mat far_from_edges;
  cv::Mat gray;
  cv::cvtColor(expected, gray, cv::COLOR_BGR2GRAY);
  cv::Canny(gray, far_from_edges, 10, 30);
  cv::dilate(far_from_edges, far_from_edges, cv::Mat::ones(15, 15, CV_8U));
  const cv::Scalar mean_error = cv::mean(diff, ~far_from_edges);
  for (int k = 0; k < 3; ++k)
    EXPECT_LT(mean_error[k], 6.0) << "channel " << k;
  // Without the correction the colour cast stays.
  const cv::Mat raw = rectify_canvas(image, loc, l, {2.0, false});
  cv::absdiff(raw, expected, diff);
  EXPECT_GT(cv::mean(diff, ~far_from_edges)[0], 10.0);
}

// A spot lamp left of the middle, in linear light as light works: the middle is lit twice as
// much as the markers at the corners, which a bilinear blend of the four cannot follow.
cv::Mat lit_by_a_lamp(const cv::Mat& photo) {
  cv::Mat out(photo.size(), CV_8UC3);
  const cv::Point2d lamp(0.4 * photo.cols, 0.5 * photo.rows);
  const double reach = 0.25 * photo.cols;
  for (int i = 0; i < photo.rows; ++i) {
    for (int j = 0; j < photo.cols; ++j) {
      const double d = cv::norm(cv::Point2d(j, i) - lamp) / reach;
      const double light = 0.5 + 0.5 * std::exp(-d * d);
      for (int k = 0; k < 3; ++k) {
        const double albedo = srgb_to_linear(photo.at<cv::Vec3b>(i, j)[k] / 255.0);
        out.at<cv::Vec3b>(i, j)[k] =
            cv::saturate_cast<uchar>(255.0 * linear_to_srgb(0.02 + 0.95 * light * albedo));
      }
    }
  }
  return out;
}

TEST(CanvasMarkers, AFlatFieldFromTheBlankCanvasRemovesALampsFallOff) {
  const CanvasMarkerLayout l;
  const cv::Mat picture = test_picture(l, 3.0);
  const CameraModel cam = camera();
  const cv::Mat blank_picture(picture.size(), CV_8UC3, cv::Scalar::all(255));
  const cv::Mat painted = lit_by_a_lamp(
      photograph(draw_canvas_with_markers(l, 3.0, picture), cam, 20.0, 850.0, l).image);
  const cv::Mat blank = lit_by_a_lamp(
      photograph(draw_canvas_with_markers(l, 3.0, blank_picture), cam, 20.0, 850.0, l).image);
  const CanvasLocation where_blank = locate_canvas(blank, {}, cam);
  const CanvasLocation where = locate_canvas(painted, {}, cam);
  RectifyCanvasOptions o{2.0, true};
  const cv::Mat by_markers = rectify_canvas(painted, where, l, o);
  o.flat_field = flat_field_from_blank(blank, where_blank, l, o);
  const cv::Mat flat = rectify_canvas(painted, where, l, o);
  cv::Mat expected;
  cv::resize(picture, expected, flat.size(), 0, 0, cv::INTER_AREA);
  const double markers_only = easel::testing::paint_colour_error(by_markers, expected, 7);
  const double with_flat = easel::testing::paint_colour_error(flat, expected, 7);
  std::cout << "mean ΔE76 of the painted blocks: markers only " << markers_only
            << ", with the flat field " << with_flat << "\n";
  EXPECT_GT(markers_only, 4.0) << "the fall-off is not bilinear between the markers";
  EXPECT_LT(with_flat, 1.0);
  // A darker exposure later: the markers scale the flat field.
  cv::Mat dimmer;
  painted.convertTo(dimmer, -1, 0.8);
  const CanvasLocation where_dim = locate_canvas(dimmer, {}, cam);
  EXPECT_LT(
      easel::testing::paint_colour_error(rectify_canvas(dimmer, where_dim, l, o), expected, 7),
      2.5);
  o.flat_field->linear = cv::Mat(10, 10, CV_32FC3);
  EXPECT_THROW((void)rectify_canvas(painted, where, l, o), std::invalid_argument);
}

TEST(CanvasMarkers, APhotoWithoutAMarkerNamesTheMissingIds) {
  const CanvasMarkerLayout l;
  PrintableCanvas sheet = draw_canvas_with_markers(l, 2.0);
  // Cover the bottom-left marker.
  const cv::Rect2d t = l.tile_mm(CanvasCorner::bottom_left);
  cv::rectangle(sheet.bgr,
                cv::Rect(static_cast<int>(sheet.canvas_origin_px.x + t.x * 2),
                         static_cast<int>(sheet.canvas_origin_px.y + t.y * 2),
                         static_cast<int>(t.width * 2), static_cast<int>(t.height * 2)),
                cv::Scalar(255, 255, 255), -1);
  EXPECT_THAT(
      [&] { (void)locate_canvas(sheet.bgr, {}); },
      ::testing::ThrowsMessage<CanvasNotFound>(::testing::AllOf(
          ::testing::HasSubstr("not found: id 3 (bottom-left)"), ::testing::HasSubstr("saw 3"))));
  const cv::Mat blank(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  EXPECT_THAT([&] { (void)locate_canvas(blank, {}); },
              ::testing::ThrowsMessage<CanvasNotFound>(::testing::HasSubstr(
                  "id 0 (top-left), 1 (top-right), 2 (bottom-right), 3 (bottom-left)")));
  EXPECT_THROW((void)locate_canvas(cv::Mat(), {}), std::invalid_argument);
  // A hand-made location without measured levels cannot be corrected photometrically.
  CanvasLocation bare;
  bare.image_to_canvas = cv::Matx33d::eye();
  EXPECT_THAT(
      [&] {
        (void)rectify_canvas(blank, bare, l, {2.0, true});
      },
      ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("levels[0]")));
  EXPECT_EQ(rectify_canvas(blank, bare, l, {2.0, false}).size(), cv::Size(800, 600));
}

}  // namespace
}  // namespace easel::perception
