// POST /v1/captures from `dir:` stereo cameras (folders of rendered pairs standing in for the
// devices), jobs submitted from a capture, and the refusals: no camera, an absent device, a camera
// that runs out of frames.

#include <fstream>

#include "server_fixture.hpp"

namespace easel::server::testing {
namespace {

using namespace std::chrono_literals;

void write(const std::filesystem::path& p, const std::string& bytes) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << bytes;
}

class CapturesTest : public ServerTest {
 protected:
  // `pairs` rendered pairs in two folders, the camera over them, at most `keep` captures.
  void start_with_pairs(int pairs, std::size_t keep) {
    const auto root = scratch_.path() / "camera";
    for (int i = 0; i < pairs; ++i) {
      write(root / "left" / ("frame" + std::to_string(i) + ".png"), synthetic_png(96, 64, 2 * i));
      write(root / "right" / ("frame" + std::to_string(i) + ".png"),
            synthetic_png(96, 64, 2 * i + 1));
    }
    auto o = options();
    o.captures.stereo_camera =
        "dir:" + (root / "left").string() + "+dir:" + (root / "right").string();
    o.captures.max_captures = keep;
    start(std::move(o));
  }
};

TEST_F(CapturesTest, TakesPairsStoresThemAndJobsRunFromThem) {
  start_with_pairs(3, 2);
  WsClient events(port_, "/v1/events?since=0");
  const auto bg = http_request(port_, "POST", "/v1/captures?background=true");
  ASSERT_EQ(bg.status, 201) << bg.body;
  EXPECT_EQ(bg.json().at("background"), true);
  EXPECT_EQ(bg.json().at("width"), 96);
  const std::string bg_id = bg.json().at("id");
  EXPECT_EQ(bg.header("location"), "/v1/captures/" + bg_id);
  const auto scene = http_request(port_, "POST", "/v1/captures");
  ASSERT_EQ(scene.status, 201) << scene.body;
  const std::string id = scene.json().at("id");
  const auto left = http_request(port_, "GET", scene.json().at("images").at("left"));
  EXPECT_EQ(left.status, 200);
  EXPECT_EQ(left.header("content-type"), "image/png");
  EXPECT_EQ(left.body.substr(1, 3), "PNG");
  const auto list = http_request(port_, "GET", "/v1/captures").json();
  ASSERT_EQ(list.at("captures").size(), 2U);
  EXPECT_EQ(list.at("captures")[0].at("id"), id);  // newest first

  // A job from the pair and its background.
  const auto [type, body] = multipart({{"capture", id, "", ""},
                                       {"background_capture", bg_id, "", ""},
                                       {"params", R"({"sketch": {"steps": 2}})", "", ""}});
  const auto job = http_request(port_, "POST", "/v1/jobs", body, {{"Content-Type", type}});
  ASSERT_EQ(job.status, 202) << job.body;
  const std::string job_id = job.json().at("id");
  EXPECT_EQ(wait_for_state(port_, job_id, "succeeded").at("state"), "succeeded");
  const auto uploads = scratch_.path() / "data/jobs" / job_id / "uploads";
  EXPECT_TRUE(std::filesystem::is_regular_file(uploads / "left.png"));
  EXPECT_TRUE(std::filesystem::is_regular_file(uploads / "background_right.png"));

  // Bad references are 422s naming the field.
  const auto [t2, b2] = multipart({{"capture", std::string(32, 'f'), "", ""}});
  const auto unknown = http_request(port_, "POST", "/v1/jobs", b2, {{"Content-Type", t2}});
  EXPECT_EQ(unknown.status, 422);
  EXPECT_EQ(unknown.json().at("errors")[0].at("field"), "capture");
  const auto [t3, b3] = multipart({{"background_capture", bg_id, "", ""}});
  EXPECT_EQ(http_request(port_, "POST", "/v1/jobs", b3, {{"Content-Type", t3}}).status, 422);

  // A third capture pushes the oldest out; a fourth finds the camera out of frames.
  ASSERT_EQ(http_request(port_, "POST", "/v1/captures").status, 201);
  const auto kept = http_request(port_, "GET", "/v1/captures").json().at("captures");
  ASSERT_EQ(kept.size(), 2U);
  EXPECT_NE(kept[1].at("id"), bg_id);
  EXPECT_EQ(http_request(port_, "GET", "/v1/captures/" + bg_id).status, 404);
  const auto empty = http_request(port_, "POST", "/v1/captures");
  EXPECT_EQ(empty.status, 503) << empty.body;
  EXPECT_NE(empty.json().at("detail").get<std::string>().find("dir:"), std::string::npos);

  std::vector<WsMessage> seen;
  (void)events.read_until([](const nlohmann::json& e) { return e.at("type") == "capture-failed"; },
                          seen);
  int started = 0, done = 0;
  for (const auto& m : seen) {
    if (m.binary) continue;
    const auto e = m.json();
    if (e.at("type") == "capture-started") ++started;
    if (e.at("type") == "capture-done") {
      ++done;
      EXPECT_EQ(e.at("job"), "");
      EXPECT_EQ(e.at("capture").get<std::string>().size(), 32U);
    }
  }
  EXPECT_EQ(started, 4);
  EXPECT_EQ(done, 3);
}

TEST_F(CapturesTest, WithoutACameraOrWithAnAbsentOneNothingIsCaptured) {
  start();
  const auto none = http_request(port_, "POST", "/v1/captures");
  EXPECT_EQ(none.status, 409);
  EXPECT_NE(none.json().at("detail").get<std::string>().find("--stereo-camera"), std::string::npos);
  EXPECT_EQ(http_request(port_, "GET", "/v1/captures").json().at("captures").size(), 0U);
  EXPECT_EQ(http_request(port_, "DELETE", "/v1/captures").status, 405);
  EXPECT_EQ(http_request(port_, "POST", "/v1/captures?flash=on").status, 400);
  stop();

  auto o = options();
  o.captures.stereo_camera = "v4l2:/dev/video99+v4l2:/dev/video98";
  start(std::move(o));
  const auto absent = http_request(port_, "POST", "/v1/captures");
  EXPECT_EQ(absent.status, 503) << absent.body;
  EXPECT_NE(absent.json().at("detail").get<std::string>().find("/dev/video9"), std::string::npos)
      << absent.body;
  EXPECT_EQ(http_request(port_, "GET", "/v1/captures").json().at("captures").size(), 0U);
  EXPECT_EQ(http_request(port_, "GET", "/v1/jobs").json().at("jobs").size(), 0U);
}

}  // namespace
}  // namespace easel::server::testing
