// Jobs that paint with the simulated arm (pipeline::make_arm("sim:...")): arm events on the
// WebSocket, the last one in GET /v1/robot, and pause / cancel reaching the arm mid-round.

#include "easel/pipeline/arm.hpp"

#include <opencv2/imgproc.hpp>

#include "disc_target_stages.hpp"
#include "easel/protocol/event.hpp"
#include "easel/testing/disc_target.hpp"
#include "server_fixture.hpp"

namespace easel::server::testing {
namespace {

using namespace std::chrono_literals;

// Fine brushes: a few hundred strokes, so the job is still painting when a pause or a cancel
// sent after the third stroke arrives.
const std::string kParams =
    R"({"plan": {"canvas_width_mm": 160.0, "canvas_height_mm": 120.0, "radii_mm": [2.0]},
        "paint": {"rounds": 0}})";

class ArmServerTest : public ServerTest {
 protected:
  void SetUp() override {
    auto o = options();
    o.stages = disc_target_painting_stages();
    o.arm = pipeline::make_arm(
        "sim:" + (easel::testing::source_dir() / "assets/studio/scene.json").string());
    arm_ = o.arm;
    start(std::move(o));
  }
  std::string submit() {
    const auto sub = submit_job(port_, kParams);
    EXPECT_EQ(sub.status, 202) << sub.body;
    return sub.json().at("id");
  }
  // Follows the job until `strokes` strokes of the paint stage are done.
  static void wait_for_strokes(WsClient& ws, int strokes, std::vector<WsMessage>& seen) {
    (void)ws.read_until(
        [&](const nlohmann::json& e) {
          return e.at("type") == "arm" && e.at("strokes_done").get<int>() >= strokes;
        },
        seen, 60s);
  }
  std::shared_ptr<pipeline::Arm> arm_;
};

TEST_F(ArmServerTest, TheStreamCarriesArmStatesAndTheRobotRouteTheLastOne) {
  const std::string id = submit();
  WsClient ws(port_, "/v1/jobs/" + id + "/events?since=0");
  std::vector<WsMessage> seen;
  (void)ws.read_until(
      [](const nlohmann::json& e) { return e.at("type") == "job" && e.at("state") == "succeeded"; },
      seen, 120s);
  const auto dof = static_cast<std::size_t>(arm_->driver().capabilities().degrees_of_freedom);
  std::vector<nlohmann::json> arm;
  std::uint64_t last_seq = 0;
  for (const auto& m : seen) {
    if (m.binary) continue;
    const auto e = m.json();
    EXPECT_GT(e.at("seq").get<std::uint64_t>(), last_seq);
    last_seq = e.at("seq");
    if (e.at("type") == "arm") arm.push_back(e);
  }
  ASSERT_GE(arm.size(), 2U);
  for (std::size_t i = 0; i < arm.size(); ++i) {
    const auto& e = arm[i];
    // Round-trips through the protocol type (strict about every field).
    EXPECT_NO_THROW((void)e.get<protocol::Event>()) << e.dump();
    EXPECT_EQ(e.at("job"), id);
    EXPECT_EQ(e.at("joints").size(), dof) << e.dump();
    EXPECT_EQ(e.at("tool_mm").size(), 3U);
    EXPECT_EQ(e.at("tool_rotation").size(), 3U);
    EXPECT_GE(e.at("force_n").get<double>(), 0.0);
    EXPECT_GT(e.at("strokes_total").get<int>(), 0);
    if (i > 0) {
      EXPECT_GE(e.at("strokes_done").get<int>(), arm[i - 1].at("strokes_done").get<int>());
    }
  }
  EXPECT_TRUE(std::any_of(arm.begin(), arm.end(),
                          [](const nlohmann::json& e) { return e.at("state") == "executing"; }));
  const auto robot = http_request(port_, "GET", "/v1/robot").json();
  ASSERT_TRUE(robot.at("arm").is_object()) << robot.dump();
  EXPECT_EQ(robot.at("arm").at("type"), "arm");
  EXPECT_EQ(robot.at("arm").at("job"), id);
  // Arm states are latest-wins and sent after the event FIFO, so the job's last one may reach the
  // stream after its "succeeded" event: the one the robot route reports must be that last one.
  const auto robot_seq = robot.at("arm").at("seq").get<std::uint64_t>();
  ASSERT_GE(robot_seq, arm.back().at("seq").get<std::uint64_t>());
  if (robot_seq != arm.back().at("seq").get<std::uint64_t>()) {
    const auto last = ws.read_until(
        [&](const nlohmann::json& e) { return e.at("type") == "arm" && e.at("seq") == robot_seq; },
        seen, 20s);
    EXPECT_EQ(last.at("job"), id);
  }
}

TEST_F(ArmServerTest, APauseHoldsTheArmMidRoundAndAResumeFinishesTheJob) {
  const std::string id = submit();
  WsClient ws(port_, "/v1/jobs/" + id + "/events?since=0");
  std::vector<WsMessage> seen;
  wait_for_strokes(ws, 3, seen);
  EXPECT_EQ(http_request(port_, "POST", "/v1/jobs/" + id + ":pause").status, 202);
  ASSERT_EQ(wait_for_state(port_, id, "paused", 60s).at("state"), "paused");
  EXPECT_EQ(arm_->driver().state().driver_state, robot::DriverState::paused);
  // The held arm's state reaches the stream too.
  (void)ws.read_until(
      [](const nlohmann::json& e) { return e.at("type") == "arm" && e.at("state") == "paused"; },
      seen, 20s);
  // A stroke the arm finished just before the hold (it was in a dip or a transition) may be
  // acknowledged just after it; from then on the count stands still.
  std::this_thread::sleep_for(300ms);
  const int held_at = http_request(port_, "GET", "/v1/robot").json().at("arm").at("strokes_done");
  std::this_thread::sleep_for(500ms);
  const auto robot = http_request(port_, "GET", "/v1/robot").json();
  EXPECT_EQ(robot.at("arm").at("strokes_done"), held_at) << "no stroke while paused";
  EXPECT_EQ(robot.at("state"), "paused");
  EXPECT_EQ(http_request(port_, "POST", "/v1/jobs/" + id + ":resume").status, 200);
  const auto job = wait_for_state(port_, id, "succeeded", 120s);
  ASSERT_EQ(job.at("state"), "succeeded") << job.dump();
  const auto ex = http_request(port_, "GET", "/v1/jobs/" + id + "/artifacts/execution.json").json();
  EXPECT_EQ(ex.at("strokes_executed"), ex.at("strokes_planned"));
  EXPECT_GT(ex.at("strokes_executed").get<int>(), held_at);
}

TEST_F(ArmServerTest, ACancelStopsTheArmBetweenStrokesAndKeepsTheCanvas) {
  const std::string id = submit();
  WsClient ws(port_, "/v1/jobs/" + id + "/events?since=0");
  std::vector<WsMessage> seen;
  wait_for_strokes(ws, 3, seen);
  EXPECT_EQ(http_request(port_, "POST", "/v1/jobs/" + id + ":cancel").status, 202);
  const auto job = wait_for_state(port_, id, "cancelled", 60s);
  ASSERT_EQ(job.at("state"), "cancelled") << job.dump();
  EXPECT_NE(job.at("error").get<std::string>().find("strokes"), std::string::npos) << job.dump();
  const auto ex = http_request(port_, "GET", "/v1/jobs/" + id + "/artifacts/execution.json").json();
  EXPECT_TRUE(ex.value("cancelled", false));
  EXPECT_GE(ex.at("strokes_executed").get<int>(), 3);
  EXPECT_LT(ex.at("strokes_executed").get<int>(), ex.at("strokes_planned").get<int>());
  const auto canvas = http_request(port_, "GET", "/v1/jobs/" + id + "/artifacts/canvas.png");
  EXPECT_EQ(canvas.status, 200);
  EXPECT_EQ(canvas.header("content-type"), "image/png");
  EXPECT_EQ(arm_->driver().state().driver_state, robot::DriverState::idle);
}

}  // namespace
}  // namespace easel::server::testing
