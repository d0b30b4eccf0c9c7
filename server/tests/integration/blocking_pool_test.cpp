// Long requests (uploads, calibrations, captures, canvas photos) are handled on the blocking pool,
// not on an I/O thread: with a single I/O thread, a health check is answered while a stereo
// calibration of many board-less pairs is still running, and a long request beyond
// max_blocking_requests is refused with 503 instead of queueing.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/http/read.hpp>
#include <boost/beast/http/string_body.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <thread>

#include "server_fixture.hpp"

namespace easel::server::testing {
namespace {

namespace net = boost::asio;
namespace http = boost::beast::http;
using ::testing::HasSubstr;

// Cluttered pictures without a chessboard: the detector tries every threshold on each before giving
// up, so a set of them keeps the calibration busy for a good while on any machine.
std::string cluttered_png(std::mt19937& rng) {
  cv::Mat image(960, 1280, CV_8UC3, cv::Scalar(128, 128, 128));
  std::uniform_int_distribution<int> x(0, 1279), y(0, 959), c(0, 255), side(8, 80);
  for (int i = 0; i < 600; ++i) {
    const cv::Point p(x(rng), y(rng));
    cv::rectangle(image, p, p + cv::Point(side(rng), side(rng)), cv::Scalar(c(rng), c(rng), c(rng)),
                  cv::FILLED);
  }
  std::vector<uchar> bytes;
  EXPECT_TRUE(cv::imencode(".png", image, bytes));
  return {bytes.begin(), bytes.end()};
}

std::string stereo_calibration_request(int pairs) {
  std::mt19937 rng(7);
  std::vector<FormField> fields{
      {"options", R"({"board": [9, 6], "square": 0.025})", "application/json", ""}};
  for (int i = 0; i < pairs; ++i) {
    fields.push_back({"left_" + std::to_string(i), cluttered_png(rng), "image/png", "l.png"});
    fields.push_back({"right_" + std::to_string(i), cluttered_png(rng), "image/png", "r.png"});
  }
  auto [type, body] = multipart(fields);
  return "POST /v1/calibrations/stereo HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: " + type +
         "\r\nContent-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}

class BlockingPool : public ServerTest {
 protected:
  // Sends a whole request on its own connection without reading the answer, and waits until the
  // server has handed it to the blocking pool (its gauge in /metrics, itself a short request).
  void send_unanswered(const std::string& request) {
    net::ip::tcp::resolver resolver(ioc_);
    net::connect(socket_, resolver.resolve("127.0.0.1", std::to_string(port_)));
    net::write(socket_, net::buffer(request));
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
    while (http_request(port_, "GET", "/metrics").body.find("\neasel_blocking_requests 1\n") ==
           std::string::npos) {
      ASSERT_LT(std::chrono::steady_clock::now(), deadline)
          << "the calibration never reached the pool";
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  http::response<http::string_body> read_answer() {
    boost::beast::flat_buffer buffer;
    http::response<http::string_body> res;
    http::read(socket_, buffer, res);
    return res;
  }

  net::io_context ioc_;
  net::ip::tcp::socket socket_{ioc_};
};

TEST_F(BlockingPool, AHealthCheckIsAnsweredWhileACalibrationRunsOnTheOnlyIoThread) {
  auto o = options();
  o.io_threads = 1;  // without the pool, the calibration would hold the only I/O thread
  start(std::move(o));
  send_unanswered(stereo_calibration_request(12));

  const auto health = http_request(port_, "GET", "/healthz");
  EXPECT_EQ(health.status, 200);
  // Answered while the calibration had not answered yet.
  EXPECT_EQ(socket_.available(), 0U) << "the calibration answered before the health check";

  const auto calibration = read_answer();
  EXPECT_EQ(calibration.result_int(), 422) << calibration.body();
  EXPECT_THAT(calibration.body(), HasSubstr("board"));
}

TEST_F(BlockingPool, ALongRequestBeyondTheLimitIsRefusedWith503) {
  auto o = options();
  o.http.blocking_threads = 1;
  o.http.max_blocking_requests = 1;
  start(std::move(o));
  send_unanswered(stereo_calibration_request(12));

  // Another long request (a capture) while the calibration fills the pool: refused, not queued.
  const auto refused = http_request(port_, "POST", "/v1/captures");
  EXPECT_EQ(refused.status, 503) << refused.body;
  EXPECT_THAT(refused.body, HasSubstr("busy"));
  EXPECT_FALSE(refused.header("retry-after").empty());
  // Short requests are not counted against the pool.
  EXPECT_EQ(http_request(port_, "GET", "/v1/jobs").status, 200);

  EXPECT_EQ(read_answer().result_int(), 422);
  // With the pool free again, the capture is handled (this server has no camera: 409).
  EXPECT_EQ(http_request(port_, "POST", "/v1/captures").status, 409);
}

}  // namespace
}  // namespace easel::server::testing
