// Calibration records through real HTTP: POST /v1/calibrations/{stereo,colour,canvas} run the
// calibrations on uploaded images, the results are listed, fetched with their files, shown in
// GET /v1/robot, and still there after a restart.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "easel/perception/canvas_markers.hpp"
#include "easel/perception/colour_calibration.hpp"
#include "easel/perception/stereo_calibration.hpp"
#include "easel/pipeline/arm.hpp"
#include "easel/testing/chessboard_rig.hpp"
#include "easel/testing/colour_cast.hpp"
#include "server_fixture.hpp"

namespace easel::server::testing {
namespace {

using ::testing::HasSubstr;

std::string png(const cv::Mat& image) {
  std::vector<uchar> bytes;
  EXPECT_TRUE(cv::imencode(".png", image, bytes));
  return {bytes.begin(), bytes.end()};
}

HttpResult post_form(std::uint16_t port, const std::string& target,
                     const std::vector<FormField>& fields) {
  auto [type, body] = multipart(fields);
  return http_request(port, "POST", target, body, {{"Content-Type", type}});
}

cv::Mat cast_chart_photo() {
  const std::array<cv::Point2f, 4> corners{{{330, 260}, {1000, 300}, {960, 740}, {300, 700}}};
  return easel::testing::photograph(perception::draw_colour_chart(80), {1280, 960}, corners,
                                    easel::testing::warm_cast(), 1.2, 2.0, 5);
}

std::vector<FormField> stereo_fields(int pairs, const std::string& options) {
  std::vector<cv::Mat> lefts, rights;
  easel::testing::chessboard::render_pairs(easel::testing::chessboard::Rig{}, pairs, lefts, rights);
  std::vector<FormField> fields{{"options", options, "application/json", ""}};
  for (std::size_t i = 0; i < lefts.size(); ++i) {
    fields.push_back({"left_" + std::to_string(i), png(lefts[i]), "image/png", "l.png"});
    fields.push_back({"right_" + std::to_string(i), png(rights[i]), "image/png", "r.png"});
  }
  return fields;
}

class CalibrationsTest : public ServerTest {
 protected:
  void SetUp() override { start(); }
};

TEST_F(CalibrationsTest, StereoAndColourAreRecordedShownByRobotAndSurviveARestart) {
  const auto stereo = post_form(port_, "/v1/calibrations/stereo",
                                stereo_fields(6, R"({"board": [9, 6], "square": 0.025})"));
  ASSERT_EQ(stereo.status, 201) << stereo.body;
  const auto s = stereo.json();
  EXPECT_EQ(s["kind"], "stereo");
  EXPECT_LT(s["summary"]["rms_reprojection_px"].get<double>(), 1.0);
  EXPECT_LT(s["summary"]["epipolar_error_px"].get<double>(), 1.0);
  EXPECT_EQ(s["summary"]["image_size"], nlohmann::json({640, 480}));
  EXPECT_EQ(s["summary"]["left_coverage"]["views_per_cell"].size(), 9u);

  const auto colour = post_form(port_, "/v1/calibrations/colour",
                                {{"image", png(cast_chart_photo()), "image/png", "chart.png"}});
  ASSERT_EQ(colour.status, 201) << colour.body;
  const auto c = colour.json();
  const auto& de = c["summary"]["delta_e2000"];
  EXPECT_GT(de["before"]["mean"].get<double>(), 8.0);
  EXPECT_LT(de["after"]["mean"].get<double>(), 3.0);

  // The files are the calibrations themselves.
  const auto stereo_file = http_request(
      port_, "GET", "/v1/calibrations/" + std::to_string(s["id"].get<int>()) + "/file");
  ASSERT_EQ(stereo_file.status, 200);
  const auto calibration = perception::parse_stereo_calibration(stereo_file.body);
  EXPECT_NEAR(calibration.M1.at<double>(0, 0), easel::testing::chessboard::Rig{}.focal, 5.0);
  const auto colour_file = http_request(
      port_, "GET", "/v1/calibrations/" + std::to_string(c["id"].get<int>()) + "/file");
  ASSERT_EQ(colour_file.status, 200);
  EXPECT_NEAR(perception::parse_colour_calibration(colour_file.body).after.mean,
              de["after"]["mean"].get<double>(), 1e-6);

  stop();
  start();  // the same data directory
  const auto robot = http_request(port_, "GET", "/v1/robot");
  ASSERT_EQ(robot.status, 200);
  const auto cal = robot.json()["calibration"];
  EXPECT_EQ(cal["stereo"]["id"], s["id"]);
  EXPECT_EQ(cal["stereo"]["summary"]["rms_reprojection_px"], s["summary"]["rms_reprojection_px"]);
  EXPECT_EQ(cal["colour"]["summary"]["delta_e2000"], de);
  EXPECT_TRUE(cal["canvas"].is_null());
  const auto list = http_request(port_, "GET", "/v1/calibrations").json()["calibrations"];
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0]["kind"], "colour");  // newest first
  const auto one =
      http_request(port_, "GET", "/v1/calibrations/" + std::to_string(s["id"].get<int>()));
  EXPECT_EQ(one.json()["summary"], s["summary"]);
}

TEST_F(CalibrationsTest, TheLatestColourCalibrationCorrectsTheArmsCanvasPhotos) {
  stop();
  ServerOptions o = options();
  o.arm = pipeline::make_arm("sim?canvas=posted");
  const std::shared_ptr<pipeline::Arm> arm = o.arm;
  ASSERT_NE(arm->canvas_inbox(), nullptr);
  start(o);
  EXPECT_FALSE(arm->canvas_inbox()->photo_options().colour_model.has_value());

  const auto colour = post_form(port_, "/v1/calibrations/colour",
                                {{"image", png(cast_chart_photo()), "image/png", "chart.png"}});
  ASSERT_EQ(colour.status, 201) << colour.body;
  const auto file = http_request(
      port_, "GET", "/v1/calibrations/" + std::to_string(colour.json()["id"].get<int>()) + "/file");
  ASSERT_EQ(file.status, 200);
  const perception::ColourModel posted = perception::parse_colour_calibration(file.body).model;
  const auto in_force = arm->canvas_inbox()->photo_options().colour_model;
  ASSERT_TRUE(in_force.has_value()) << "a new colour calibration applies at once";
  EXPECT_EQ(in_force->gamma, posted.gamma);
  EXPECT_EQ(in_force->matrix, posted.matrix);

  // A restarted server (a fresh arm) takes the stored one.
  stop();
  o = options();
  o.arm = pipeline::make_arm("sim?canvas=posted");
  const std::shared_ptr<pipeline::Arm> fresh = o.arm;
  start(o);
  const auto restored = fresh->canvas_inbox()->photo_options().colour_model;
  ASSERT_TRUE(restored.has_value());
  EXPECT_EQ(restored->matrix, posted.matrix);
}

TEST_F(CalibrationsTest, FailuresAreProblemsNamingThePart) {
  const cv::Mat grey(960, 1280, CV_8UC3, cv::Scalar(120, 130, 140));
  const auto no_chart =
      post_form(port_, "/v1/calibrations/colour", {{"image", png(grey), "image/png", "x.png"}});
  EXPECT_EQ(no_chart.status, 422);
  EXPECT_EQ(no_chart.header("content-type"), "application/problem+json");
  EXPECT_THAT(no_chart.body, HasSubstr("no 24-patch ColorChecker"));
  EXPECT_EQ(no_chart.json()["errors"][0]["field"], "image");

  // One of three pairs has no board in its left view: fewer than the 3 pairs needed remain.
  auto fields = stereo_fields(3, R"({"board": [9, 6], "square": 0.025})");
  fields[1].content = png(cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(90)));
  const auto stereo = post_form(port_, "/v1/calibrations/stereo", fields);
  EXPECT_EQ(stereo.status, 422) << stereo.body;
  EXPECT_THAT(stereo.body, HasSubstr("left_0"));

  const auto bad_options = post_form(port_, "/v1/calibrations/stereo",
                                     stereo_fields(1, R"({"board": [9], "square": 0.025})"));
  EXPECT_EQ(bad_options.status, 422);
  EXPECT_EQ(bad_options.json()["errors"][0]["field"], "options.board");
  const auto unpaired = post_form(port_, "/v1/calibrations/stereo",
                                  {{"options", R"({"board": [9, 6], "square": 0.025})", "", ""},
                                   {"left_0", png(grey), "image/png", "l.png"}});
  EXPECT_EQ(unpaired.status, 422);
  EXPECT_EQ(unpaired.json()["errors"][0]["field"], "right_0");
  const auto not_an_image =
      post_form(port_, "/v1/calibrations/colour", {{"image", "hello", "image/png", "x.png"}});
  EXPECT_EQ(not_an_image.status, 422);
  EXPECT_EQ(http_request(port_, "GET", "/v1/calibrations/colour").status, 405);
  EXPECT_EQ(http_request(port_, "GET", "/v1/calibrations/999").status, 404);
  EXPECT_EQ(http_request(port_, "GET", "/v1/calibrations/abc").status, 404);
  EXPECT_EQ(http_request(port_, "GET", "/v1/calibrations?limit=0").status, 400);
  // Nothing was recorded.
  EXPECT_TRUE(http_request(port_, "GET", "/v1/calibrations").json()["calibrations"].empty());
}

TEST_F(CalibrationsTest, ACanvasPhotoRecordsTheMarkerResidual) {
  const perception::CanvasMarkerLayout layout;
  const auto sheet = perception::draw_canvas_with_markers(layout, 1.5);
  const auto r = post_form(port_, "/v1/calibrations/canvas",
                           {{"image", png(sheet.bgr), "image/png", "c.png"}});
  ASSERT_EQ(r.status, 201) << r.body;
  EXPECT_LT(r.json()["summary"]["marker_reprojection_rms_px"].get<double>(), 1.0);
  EXPECT_EQ(http_request(port_, "GET", "/v1/robot").json()["calibration"]["canvas"]["id"],
            r.json()["id"]);
}

}  // namespace
}  // namespace easel::server::testing
