// Canvas photos for the feedback loop: located by the markers, refused with a reason, and handed
// from the poster's thread to the waiting stage.
#include "easel/pipeline/canvas_photos.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <thread>

namespace easel::pipeline {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// The printable sheet seen by a camera: slightly rotated and scaled, on a grey table.
cv::Mat photo_of_sheet(const CanvasPhotoOptions& o, const cv::Mat& canvas_bgr) {
  const perception::PrintableCanvas sheet =
      perception::draw_canvas_with_markers(o.layout, 2.0, canvas_bgr);
  const cv::Mat rot = cv::getRotationMatrix2D(cv::Point2f(static_cast<float>(sheet.bgr.cols) / 2.f,
                                                          static_cast<float>(sheet.bgr.rows) / 2.f),
                                              4.0, 0.9);
  cv::Mat photo;
  cv::warpAffine(sheet.bgr, photo, rot, sheet.bgr.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                 cv::Scalar::all(90));
  return photo;
}

CanvasPhotoOptions options() {
  CanvasPhotoOptions o;
  o.layout.canvas_width_mm = 400.0;
  o.layout.canvas_height_mm = 300.0;
  o.px_per_mm = 2.0;
  return o;
}

TEST(CanvasFromPhoto, LocatesRectifiesAndRefusesWithAReason) {
  const CanvasPhotoOptions o = options();
  cv::Mat canvas(600, 800, CV_8UC3, cv::Scalar(250, 250, 250));
  cv::rectangle(canvas, cv::Rect(100, 100, 300, 200), cv::Scalar(40, 60, 190), -1);
  const LocatedCanvasPhoto located = canvas_from_photo(photo_of_sheet(o, canvas), o);
  ASSERT_EQ(located.view.bgr.size(), cv::Size(800, 600));
  EXPECT_EQ(located.view.px_per_mm, 2.0);
  EXPECT_LT(located.reprojection_rms_px, 1.0);
  // The red block is back where it was painted, the paper around it white.
  const cv::Vec3b inside = located.view.bgr.at<cv::Vec3b>(200, 250);
  const cv::Vec3b outside = located.view.bgr.at<cv::Vec3b>(450, 650);
  EXPECT_GT(inside[2], 150);
  EXPECT_LT(inside[0], 90);
  EXPECT_GT(outside[0], 220);

  EXPECT_THAT([&] { (void)canvas_from_photo(cv::Mat(200, 300, CV_8UC3), o); },
              ThrowsMessage<CanvasPhotoError>(HasSubstr("smaller than the minimum 320x240")));
  EXPECT_THROW((void)canvas_from_photo(cv::Mat(), o), CanvasPhotoError);
  EXPECT_THAT([&] { (void)canvas_from_photo(cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(255)), o); },
              ThrowsMessage<perception::CanvasNotFound>(HasSubstr("id 0 (top-left)")));
}

TEST(CanvasInbox, HandsAnOfferedPhotoToTheWaitingStageOnly) {
  const CanvasPhotoOptions o = options();
  const cv::Mat photo = photo_of_sheet(o, {});
  CanvasInbox inbox(o);
  EXPECT_FALSE(inbox.waiting_for().has_value());
  EXPECT_THROW((void)inbox.offer(photo), NoCanvasRequested);
  inbox.open(1);
  EXPECT_EQ(inbox.waiting_for(), 1);
  EXPECT_FALSE(inbox.take(std::chrono::milliseconds(1)).has_value());
  // A photo without markers is refused to its sender and leaves the stage waiting.
  EXPECT_THROW((void)inbox.offer(cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(255))),
               perception::CanvasNotFound);
  std::thread poster([&] { (void)inbox.offer(photo); });
  const auto taken = inbox.take(std::chrono::seconds(20));
  poster.join();
  ASSERT_TRUE(taken.has_value());
  EXPECT_EQ(taken->photo.size(), photo.size());
  EXPECT_EQ(taken->view.bgr.size(), cv::Size(800, 600));
  inbox.close();
  EXPECT_THROW((void)inbox.offer(photo), NoCanvasRequested);
}

TEST(CanvasInbox, ColourCorrectsPhotosWithTheColourModelLastSet) {
  const CanvasPhotoOptions o = options();
  cv::Mat canvas(600, 800, CV_8UC3, cv::Scalar(250, 250, 250));
  cv::rectangle(canvas, cv::Rect(100, 100, 300, 200), cv::Scalar(40, 60, 190), -1);
  const cv::Mat photo = photo_of_sheet(o, canvas);
  perception::ColourModel model;
  model.gamma = 2.0;
  model.matrix = cv::Matx43d(0.9, 0.1, 0.0, 0.05, 0.8, 0.1, 0.0, 0.1, 0.9, 0.02, 0.0, 0.01);
  CanvasPhotoOptions corrected = o;
  corrected.colour_model = model;
  const cv::Mat plain_view = canvas_from_photo(photo, o).view.bgr;
  const cv::Mat corrected_view = canvas_from_photo(photo, corrected).view.bgr;
  cv::Mat diff;
  cv::absdiff(plain_view, corrected_view, diff);
  ASSERT_GT(cv::mean(diff)[1], 2.0) << "the model is not the identity";

  CanvasInbox inbox(o);
  auto offered = [&] {
    inbox.open(1);
    return inbox.offer(photo).view.bgr;
  };
  cv::absdiff(offered(), plain_view, diff);
  EXPECT_EQ(cv::norm(diff, cv::NORM_INF), 0.0) << "no model until one is set";
  inbox.set_colour_model(model);
  EXPECT_TRUE(inbox.photo_options().colour_model.has_value());
  cv::absdiff(offered(), corrected_view, diff);
  EXPECT_EQ(cv::norm(diff, cv::NORM_INF), 0.0);
  inbox.set_colour_model(std::nullopt);
  cv::absdiff(offered(), plain_view, diff);
  EXPECT_EQ(cv::norm(diff, cv::NORM_INF), 0.0);

  model.gamma = 0.0;
  EXPECT_THROW(inbox.set_colour_model(model), std::invalid_argument);
}

TEST(CanvasSource, NamesRoundTripAndUnknownOnesAreNamed) {
  for (const auto s :
       {CanvasSource::none, CanvasSource::rendered, CanvasSource::camera, CanvasSource::posted}) {
    EXPECT_EQ(canvas_source_from_string(to_string(s)), s);
  }
  EXPECT_THAT([] { (void)canvas_source_from_string("telepathy"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("'telepathy'")));
}

}  // namespace
}  // namespace easel::pipeline
