// Jobs whose arm takes its canvas from posted photos ("sim?canvas=posted"): after a painted round
// the job awaits a photo (state awaiting-canvas, a canvas-requested event), POST
// /v1/jobs/{id}/canvas refuses unusable photos with the reason, and a photo of the simulated canvas
// taken by the simulator's canvas camera from an oblique angle, noisy and colour-shifted, is what
// the next round is planned from.

#include <gmock/gmock.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "disc_target_stages.hpp"
#include "easel/perception/canvas_markers.hpp"
#include "easel/pipeline/arm.hpp"
#include "easel/sim/canvas_camera.hpp"
#include "easel/sim/renderer.hpp"
#include "easel/testing/disc_target.hpp"
#include "server_fixture.hpp"

namespace easel::server::testing {
namespace {

using namespace std::chrono_literals;

std::string params(int rounds, double wait_s) {
  return R"({"plan": {"canvas_width_mm": 160.0, "canvas_height_mm": 120.0, "radii_mm": [6.0]},
             "paint": {"rounds": )" +
         std::to_string(rounds) + R"(, "canvas_wait_s": )" + std::to_string(wait_s) + "}}";
}

std::string png(const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  cv::imencode(".png", image, bytes);
  return {bytes.begin(), bytes.end()};
}

// The canvas camera's photo of `canvas`, with a warm cast and noise.
cv::Mat oblique_photo(sim::CanvasCamera& camera, const cv::Mat& canvas, int seed) {
  cv::Mat f;
  camera.photograph(canvas).bgr.convertTo(f, CV_32FC3);
  cv::multiply(f, cv::Scalar(0.75, 0.9, 1.05), f);
  cv::add(f, cv::Scalar(10, 0, -8), f);
  cv::Mat noise(f.size(), CV_32FC3);
  cv::setRNGSeed(seed);
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(5.0));
  f += noise;
  cv::Mat out;
  f.convertTo(out, CV_8UC3);
  return out;
}

// The job's target (its palette colours on paper) in the canvas frame at `px_per_mm`, placed as
// the plan's mapping places it.
cv::Mat target_in_canvas(cv::Size canvas_size, double px_per_mm, const nlohmann::json& mapping) {
  const auto t = easel::testing::disc_target();
  cv::Mat target(t.mask.size(), CV_8UC3, cv::Scalar::all(255));
  for (int y = 0; y < target.rows; ++y) {
    for (int x = 0; x < target.cols; ++x) {
      const int label = t.labels.at<std::uint8_t>(y, x);
      if (label == 255) continue;
      const auto& rgb = t.palette["colours"][label]["srgb"];
      target.at<cv::Vec3b>(y, x) = cv::Vec3b(rgb[2], rgb[1], rgb[0]);
    }
  }
  const double mm_per_px = mapping.at("mm_per_px");
  const double scale = mm_per_px * px_per_mm;
  const double ox = (mapping.at("offset_mm")[0].get<double>() + 0.5 * mm_per_px) * px_per_mm - 0.5;
  const double oy = (mapping.at("offset_mm")[1].get<double>() + 0.5 * mm_per_px) * px_per_mm - 0.5;
  // Image pixel centre (x, y) lands at canvas pixel (scale x + ox, scale y + oy).
  const cv::Matx23d to_canvas(scale, 0.0, ox, 0.0, scale, oy);
  cv::Mat out;
  cv::warpAffine(target, out, to_canvas, canvas_size, cv::INTER_NEAREST, cv::BORDER_CONSTANT,
                 cv::Scalar::all(255));
  return out;
}

class CanvasPhotoTest : public ServerTest {
 protected:
  void SetUp() override {
    scene_file_ = easel::testing::source_dir() / "assets/studio/scene.json";
    auto o = options();
    o.stages = disc_target_painting_stages();
    o.arm = pipeline::make_arm("sim:" + scene_file_.string() + "?canvas=posted");
    arm_ = o.arm;
    start(std::move(o));
  }
  std::string submit(const std::string& p) {
    const auto sub = submit_job(port_, p);
    EXPECT_EQ(sub.status, 202) << sub.body;
    return sub.json().at("id");
  }
  HttpResult post_photo(const std::string& id, const std::string& body,
                        const std::string& type = "image/png") {
    return http_request(port_, "POST", "/v1/jobs/" + id + "/canvas", body,
                        {{"Content-Type", type}});
  }
  static nlohmann::json next_request(WsClient& ws, std::vector<WsMessage>& seen) {
    return ws.read_until([](const nlohmann::json& e) { return e.at("type") == "canvas-requested"; },
                         seen, 120s);
  }

  std::filesystem::path scene_file_;
  std::shared_ptr<pipeline::Arm> arm_;
};

TEST_F(CanvasPhotoTest, APostedObliquePhotoIsWhatTheNextRoundIsPlannedFrom) {
  const sim::RendererProbe probe = sim::probe_renderer();
  if (!probe.available) GTEST_SKIP() << "no renderer here: " << probe.reason;
  const std::string id = submit(params(1, 120.0));
  WsClient ws(port_, "/v1/jobs/" + id + "/events?since=0");
  std::vector<WsMessage> seen;
  const auto request = next_request(ws, seen);
  EXPECT_EQ(request.at("round"), 1);
  EXPECT_NE(request.at("message").get<std::string>().find("POST /v1/jobs/" + id + "/canvas"),
            std::string::npos);
  EXPECT_EQ(wait_for_state(port_, id, "awaiting-canvas").at("state"), "awaiting-canvas");

  // Unusable photos are refused with the reason, and the job keeps waiting.
  auto r = post_photo(id, "definitely not an image", "application/octet-stream");
  EXPECT_EQ(r.status, 422) << r.body;
  r = post_photo(id, png(cv::Mat(150, 200, CV_8UC3, cv::Scalar::all(128))));
  EXPECT_EQ(r.status, 422);
  EXPECT_NE(r.json().at("detail").get<std::string>().find("minimum 320x240"), std::string::npos)
      << r.body;
  r = post_photo(id, png(cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(255))));
  EXPECT_EQ(r.status, 422);
  EXPECT_EQ(r.json().at("type").get<std::string>().find("canvas-not-found") != std::string::npos,
            true)
      << r.body;
  EXPECT_NE(r.json().at("detail").get<std::string>().find("id 0 (top-left)"), std::string::npos);
  EXPECT_EQ(post_photo(std::string(32, 'a'), png(cv::Mat(480, 640, CV_8UC3))).status, 404);
  EXPECT_EQ(http_request(port_, "GET", "/v1/jobs/" + id + "/canvas").status, 405);
  EXPECT_EQ(wait_for_state(port_, id, "awaiting-canvas").at("state"), "awaiting-canvas");

  // The simulator's canvas after round 0, photographed as a real camera would: 30° off the
  // normal (at 45° the thin gaps a real job leaves blur at this resolution: IoU 0.898, see
  // docs/cameras.md; the 45° figure for the rectification itself is canvas_camera_test.cpp's).
  const sim::Scene scene = sim::load_scene(scene_file_);
  sim::CanvasCamera camera(scene, {1280, 960, 0.9, 30.0, 0.9});
  const cv::Mat truth = *arm_->simulated_canvas();
  const double px_per_mm = arm_->canvas_photo_options().px_per_mm;
  r = post_photo(id, png(oblique_photo(camera, truth, 11)));
  ASSERT_EQ(r.status, 202) << r.body;
  EXPECT_LT(r.json().at("reprojection_rms_px").get<double>(), 2.0);
  const auto received = ws.read_until(
      [](const nlohmann::json& e) { return e.at("type") == "canvas-received"; }, seen, 60s);
  EXPECT_EQ(received.at("round"), 1);
  EXPECT_EQ(received.at("width"), 1280);

  // Round 1, the last, is painted; nothing would be planned from a photo after it, so the job
  // finishes without asking for one.
  (void)ws.read_until(
      [](const nlohmann::json& e) { return e.at("type") == "job" && e.at("state") == "succeeded"; },
      seen, 120s);
  std::vector<std::string> states;
  int requests = 0;
  for (const auto& m : seen) {
    if (m.binary) continue;
    if (m.json().at("type") == "job") states.push_back(m.json().at("state"));
    if (m.json().at("type") == "canvas-requested") ++requests;
  }
  EXPECT_THAT(states, ::testing::Contains("awaiting-canvas"));
  EXPECT_EQ(requests, 1);

  const auto execution = nlohmann::json::parse(
      http_request(port_, "GET", "/v1/jobs/" + id + "/artifacts/execution.json").body);
  EXPECT_EQ(execution.at("canvas_source"), "posted");
  EXPECT_EQ(execution.at("canvas_photos"), 1);
  const auto feedback = nlohmann::json::parse(
      http_request(port_, "GET", "/v1/jobs/" + id + "/artifacts/feedback.json").body);
  ASSERT_EQ(feedback.at("rounds").size(), 2U);
  EXPECT_GT(feedback.at("rounds")[1].at("strokes").get<int>(), 0);
  EXPECT_EQ(
      http_request(port_, "GET", "/v1/jobs/" + id + "/artifacts/canvas_photo_round_1.jpg").status,
      200);

  // What round 1 was planned from (the posted photo, located and rectified) shows the same missing
  // paint as the simulator's own canvas, at the resolution the job sensed it.
  const auto strokes = nlohmann::json::parse(
      http_request(port_, "GET", "/v1/jobs/" + id + "/artifacts/strokes.json").body);
  const std::string seen_png =
      http_request(port_, "GET", "/v1/jobs/" + id + "/artifacts/canvas_seen_round_1.png").body;
  const cv::Mat sensed = cv::imdecode(
      cv::Mat(1, static_cast<int>(seen_png.size()), CV_8U, const_cast<char*>(seen_png.data())),
      cv::IMREAD_COLOR);
  ASSERT_EQ(sensed.size(), truth.size());
  const cv::Mat target = target_in_canvas(truth.size(), px_per_mm, strokes.at("mapping"));
  const cv::Mat truth_missing = perception::missing_paint_mask(target, truth);
  const cv::Mat seen_missing = perception::missing_paint_mask(target, sensed);
  ASSERT_GT(cv::countNonZero(truth_missing), 500);
  const double iou = perception::mask_iou(seen_missing, truth_missing);
  RecordProperty("missing_paint_iou", std::to_string(iou));
  std::printf("missing paint, posted photo vs simulator: IoU %.3f\n", iou);
  EXPECT_GE(iou, 0.9) << cv::countNonZero(truth_missing) << " px missing in truth, "
                      << cv::countNonZero(seen_missing) << " as seen";
}

TEST_F(CanvasPhotoTest, WithoutAPhotoTheFeedbackLoopEndsAfterTheWait) {
  const std::string id = submit(params(2, 0.5));
  const auto job = wait_for_state(port_, id, "succeeded", 120s);
  ASSERT_EQ(job.at("state"), "succeeded") << job.dump();
  const auto feedback = nlohmann::json::parse(
      http_request(port_, "GET", "/v1/jobs/" + id + "/artifacts/feedback.json").body);
  EXPECT_EQ(feedback.at("rounds").size(), 1U);  // the open-loop plan only
  const auto execution = nlohmann::json::parse(
      http_request(port_, "GET", "/v1/jobs/" + id + "/artifacts/execution.json").body);
  EXPECT_NE(execution.at("feedback_ended").get<std::string>().find("no canvas photo"),
            std::string::npos);
}

TEST_F(CanvasPhotoTest, AnAwaitingJobPausesResumesAndCancels) {
  const std::string id = submit(params(1, 120.0));
  // A second job waits in the queue behind it: it is not awaiting a photo.
  const std::string queued = submit(params(0, 1.0));
  WsClient ws(port_, "/v1/jobs/" + id + "/events?since=0");
  std::vector<WsMessage> seen;
  (void)next_request(ws, seen);
  const auto other = post_photo(queued, png(cv::Mat(480, 640, CV_8UC3)));
  EXPECT_EQ(other.status, 409) << other.body;
  EXPECT_NE(other.json().at("detail").get<std::string>().find("is queued"), std::string::npos);

  EXPECT_EQ(http_request(port_, "POST", "/v1/jobs/" + id + ":pause").status, 202);
  EXPECT_EQ(wait_for_state(port_, id, "paused").at("state"), "paused");
  const auto while_paused = post_photo(id, png(cv::Mat(480, 640, CV_8UC3)));
  EXPECT_EQ(while_paused.status, 409);
  EXPECT_NE(while_paused.json().at("detail").get<std::string>().find("is paused"),
            std::string::npos);
  EXPECT_EQ(http_request(port_, "POST", "/v1/jobs/" + id + ":resume").status, 200);
  // It asks again once resumed.
  (void)next_request(ws, seen);
  EXPECT_EQ(wait_for_state(port_, id, "awaiting-canvas").at("state"), "awaiting-canvas");
  const auto cancel = http_request(port_, "POST", "/v1/jobs/" + id + ":cancel");
  EXPECT_EQ(cancel.status, 202) << cancel.body;
  EXPECT_EQ(wait_for_state(port_, id, "cancelled").at("state"), "cancelled");
  (void)http_request(port_, "POST", "/v1/jobs/" + queued + ":cancel");
}

}  // namespace
}  // namespace easel::server::testing
