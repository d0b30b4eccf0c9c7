// What the server decides before its 202 about a job's images, what it serves of a job, and how
// many connections one client may hold: each refusal a 4xx (or 503) problem naming the field, the
// server serving on.

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "easel/testing/image_bytes.hpp"
#include "server_fixture.hpp"

namespace easel::server::testing {
namespace {

namespace net = boost::asio;

std::string jpeg(int width, int height) {
  cv::Mat img(height, width, CV_8UC3);
  cv::randu(img, 0, 255);
  std::vector<unsigned char> buf;
  EXPECT_TRUE(cv::imencode(".jpg", img, buf));
  return {buf.begin(), buf.end()};
}

HttpResult submit_images(std::uint16_t port,
                         const std::vector<std::pair<std::string, std::string>>& images) {
  std::vector<FormField> fields;
  fields.reserve(images.size());
  for (const auto& [name, bytes] : images) {
    fields.push_back({name, bytes, "application/octet-stream", name + ".img"});
  }
  auto [type, body] = multipart(fields);
  return http_request(port, "POST", "/v1/jobs", body, {{"Content-Type", type}});
}

std::string field_of(const HttpResult& r) {
  const auto j = r.json();
  if (!j.contains("errors") || j["errors"].empty()) {
    return "";
  }
  return j["errors"][0].value("field", "");
}

TEST_F(ServerTest, ImagesThatDoNotDecodeWhollyAreRefusedBeforeTheJobIsQueued) {
  start();
  const std::string good = synthetic_png(64, 48, 2);
  const std::string whole_jpeg = jpeg(64, 48);
  std::string corrupt_png = synthetic_png(64, 48, 1);
  for (std::size_t i = corrupt_png.size() / 2; i < corrupt_png.size() / 2 + 40; ++i) {
    corrupt_png[i] = static_cast<char>(corrupt_png[i] ^ 0x5A);
  }
  struct Case {
    const char* what;
    std::string left;
    const char* expect;
  };
  const std::vector<Case> cases = {
      {"a JPEG cut in half", whole_jpeg.substr(0, whole_jpeg.size() / 2), "truncated"},
      {"a PNG with damaged pixel data", corrupt_png, "cannot be decoded"},
      {"a 1x1 PNG", synthetic_png(1, 1, 1), "smallest image"},
  };
  for (const auto& c : cases) {
    const HttpResult r = submit_images(port_, {{"left", c.left}, {"right", good}});
    EXPECT_EQ(r.status, 422) << c.what << ": " << r.body;
    EXPECT_EQ(field_of(r), "left") << c.what << ": " << r.body;
    EXPECT_NE(r.json().value("detail", "").find(c.expect), std::string::npos)
        << c.what << ": " << r.body;
  }
  // A whole JPEG, and one with bytes after its end (some cameras append data), are taken.
  const std::string right_jpeg = jpeg(64, 48);
  EXPECT_EQ(submit_images(port_, {{"left", whole_jpeg}, {"right", right_jpeg + "tail"}}).status,
            202);
  EXPECT_EQ(http_request(port_, "GET", "/v1/jobs").json().at("jobs").size(), 1U);
}

TEST_F(ServerTest, FourFortyMegapixelBombsAreRefusedByTheJobsPixelBudget) {
  start();
  const std::string bomb =
      easel::testing::png_header_claiming(8000, 5000);  // exactly the per-image limit
  const HttpResult r = submit_images(
      port_,
      {{"left", bomb}, {"right", bomb}, {"background_left", bomb}, {"background_right", bomb}});
  EXPECT_EQ(r.status, 422) << r.body;
  EXPECT_NE(r.json().value("detail", "").find("per-job budget of 48000000"), std::string::npos)
      << r.body;
  EXPECT_FALSE(field_of(r).empty()) << r.body;
  // A pair within the budget but whose pixel data is not there: decoded, and refused.
  const HttpResult pair =
      submit_images(port_, {{"left", easel::testing::png_header_claiming(4000, 3000)},
                            {"right", easel::testing::png_header_claiming(4000, 3000)}});
  EXPECT_EQ(pair.status, 422) << pair.body;
  EXPECT_EQ(http_request(port_, "GET", "/v1/jobs").json().at("jobs").size(), 0U);
  EXPECT_EQ(http_request(port_, "GET", "/healthz").status, 200);
}

TEST_F(ServerTest, AJobServesWhatItListsAndItsManifestWithoutPaths) {
  start();
  const HttpResult submitted = submit_job(port_);
  ASSERT_EQ(submitted.status, 202) << submitted.body;
  const std::string id = submitted.json().at("id");
  const auto job = wait_for_state(port_, id, "succeeded");
  const auto base = "/v1/jobs/" + id + "/artifacts/";
  for (const auto& name : job.at("artifacts")) {
    EXPECT_EQ(http_request(port_, "GET", base + name.get<std::string>()).status, 200) << name;
  }
  const HttpResult manifest = http_request(port_, "GET", base + "manifest.json");
  ASSERT_EQ(manifest.status, 200);
  const auto inputs = manifest.json().at("inputs");
  EXPECT_EQ(inputs.at("left").at("file"), "left.png") << inputs.dump();
  EXPECT_FALSE(inputs.at("left").contains("path")) << inputs.dump();
  EXPECT_EQ(manifest.body.find(scratch_.path().string()), std::string::npos)
      << "the manifest names the data directory";
  // A file in the job directory that no stage wrote is no artifact.
  const auto work = scratch_.path() / "data" / "jobs" / id / "work";
  ASSERT_TRUE(std::filesystem::is_directory(work));
  std::ofstream(work / "notes.txt") << "not for clients";
  EXPECT_EQ(http_request(port_, "GET", base + "notes.txt").status, 404);
}

// Sends a request from `local` (any 127/8 address reaches a server on 127.0.0.1) and returns the
// status line's code.
int status_from(const std::string& local, std::uint16_t port) {
  net::io_context io;
  net::ip::tcp::socket s(io);
  s.open(net::ip::tcp::v4());
  s.bind({net::ip::make_address(local), 0});
  s.connect({net::ip::make_address("127.0.0.1"), port});
  const std::string req = "GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n";
  net::write(s, net::buffer(req));
  std::string answer;
  boost::system::error_code ec;
  std::array<char, 1024> buf{};
  while (!ec) {
    const std::size_t n = s.read_some(net::buffer(buf), ec);
    answer.append(buf.data(), n);
  }
  return raw_status(answer);
}

TEST_F(ServerTest, OneClientsIdleSocketsDoNotLockOthersOut) {
  auto o = options();
  o.http.max_connections = 8;
  o.http.max_connections_per_client = 3;
  start(o);
  net::io_context io;
  std::vector<net::ip::tcp::socket> idle;
  for (int i = 0; i < 3; ++i) {
    idle.emplace_back(io);
    idle.back().connect({net::ip::make_address("127.0.0.1"), port_});
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // accepted
  EXPECT_EQ(status_from("127.0.0.1", port_), 503);
  const HttpResult refused = http_request(port_, "GET", "/healthz");
  EXPECT_EQ(refused.status, 503);
  EXPECT_EQ(refused.header("retry-after"), "1");
  EXPECT_EQ(refused.json().value("type", "").find("too-many-connections") != std::string::npos,
            true)
      << refused.body;
  EXPECT_EQ(status_from("127.0.0.2", port_), 200) << "another client is locked out";
  idle.clear();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // closed on the server's side
  EXPECT_EQ(http_request(port_, "GET", "/healthz").status, 200);
}

}  // namespace
}  // namespace easel::server::testing

namespace easel::server::testing {
namespace {

std::string grey_png(int width, int height, int value) {
  std::vector<unsigned char> buf;
  EXPECT_TRUE(cv::imencode(".png", cv::Mat(height, width, CV_8UC1, cv::Scalar(value)), buf));
  return {buf.begin(), buf.end()};
}

HttpResult submit_with(std::uint16_t port, const std::vector<FormField>& extra) {
  std::vector<FormField> fields = {
      {"left", synthetic_png(64, 48, 1), "image/png", "l.png"},
      {"right", synthetic_png(64, 48, 2), "image/png", "r.png"},
  };
  fields.insert(fields.end(), extra.begin(), extra.end());
  auto [type, body] = multipart(fields);
  return http_request(port, "POST", "/v1/jobs", body, {{"Content-Type", type}});
}

TEST_F(ServerTest, GuidanceIsCheckedBeforeTheJobIsQueuedAndReachesTheJob) {
  start();
  struct Case {
    const char* what;
    FormField field;
    const char* expect;
  };
  const std::vector<Case> cases = {
      {"a box of three numbers", {"box", "1,2,3", "", ""}, "four integers"},
      {"a box beside the image", {"box", "100,0,10,10", "", ""}, "does not overlap"},
      {"a box over the whole image", {"box", "0,0,64,48", "", ""}, "whole image"},
      {"scribbles of another size",
       {"scribbles", grey_png(32, 24, 255), "image/png", "s.png"},
       "is 32x24 but left is 64x48"},
      {"scribbles that mark nothing",
       {"scribbles", grey_png(64, 48, 128), "image/png", "s.png"},
       "marks nothing"},
      {"a trimap without foreground",
       {"trimap", grey_png(64, 48, 0), "image/png", "t.png"},
       "no sure foreground"},
      {"an empty mask", {"mask", grey_png(64, 48, 0), "image/png", "m.png"}, "no foreground"},
  };
  for (const auto& c : cases) {
    const HttpResult r = submit_with(port_, {c.field});
    EXPECT_EQ(r.status, 422) << c.what << ": " << r.body;
    EXPECT_EQ(field_of(r), c.field.name) << c.what << ": " << r.body;
    EXPECT_NE(r.json().value("detail", "").find(c.expect), std::string::npos)
        << c.what << ": " << r.body;
  }
  EXPECT_EQ(http_request(port_, "GET", "/v1/jobs").json().at("jobs").size(), 0U);

  const HttpResult ok = submit_with(
      port_,
      {{"box", "-4,8,40,30", "", ""}, {"scribbles", grey_png(64, 48, 255), "image/png", "s.png"}});
  ASSERT_EQ(ok.status, 202) << ok.body;
  const std::string id = ok.json().at("id");
  (void)wait_for_state(port_, id, "succeeded");
  const auto box = http_request(port_, "GET", "/v1/jobs/" + id + "/artifacts/guidance_box.json");
  ASSERT_EQ(box.status, 200) << box.body;
  EXPECT_EQ(box.json().at("box"), nlohmann::json::array({0, 8, 36, 30})) << "clipped";
  const auto scribbles =
      http_request(port_, "GET", "/v1/jobs/" + id + "/artifacts/guidance_scribbles.png");
  EXPECT_EQ(scribbles.status, 200);
}

}  // namespace
}  // namespace easel::server::testing
