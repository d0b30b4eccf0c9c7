// Pause and resume over HTTP: a queued job is held in the queue, a running one pauses at its next
// checkpoint; cancel works while paused; a job paused when the server stops stays paused.

#include <thread>

#include "server_fixture.hpp"

namespace easel::server::testing {
namespace {

using namespace std::chrono_literals;

class PauseTest : public ServerTest {
 protected:
  ServerOptions stepping_options() {
    auto o = options();
    o.stages = stepping_stages(control_);
    return o;
  }
  HttpResult post(const std::string& id, const std::string& action) {
    return http_request(port_, "POST", "/v1/jobs/" + id + ":" + action);
  }
  // Submits a job and waits until its checkpointing stage has done a few steps.
  std::string running_job() {
    const auto sub = submit_job(port_);
    EXPECT_EQ(sub.status, 202) << sub.body;
    const std::string id = sub.json().at("id");
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (control_->steps_done.load() < 3 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(1ms);
    }
    EXPECT_GE(control_->steps_done.load(), 3);
    return id;
  }
};

TEST_F(PauseTest, ARunningJobPausesAtACheckpointAndResumeFinishesIt) {
  start(stepping_options());
  const std::string id = running_job();
  WsClient ws(port_, "/v1/jobs/" + id + "/events?since=0");

  const auto p = post(id, "pause");
  EXPECT_TRUE(p.status == 202 || p.status == 200) << p.status << " " << p.body;
  const auto paused = wait_for_state(port_, id, "paused");
  ASSERT_EQ(paused.at("state"), "paused") << paused.dump();
  const int held_at = control_->steps_done.load();
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(control_->steps_done.load(), held_at);  // nothing ran while paused
  EXPECT_LT(held_at, 200);
  // Idempotent: pausing a paused job answers 200 and changes nothing.
  const auto again = post(id, "pause");
  EXPECT_EQ(again.status, 200);
  EXPECT_EQ(again.json().at("state"), "paused");

  const auto r = post(id, "resume");
  EXPECT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.json().at("state"), "running");
  const auto done = wait_for_state(port_, id, "succeeded");
  EXPECT_EQ(done.at("state"), "succeeded");
  EXPECT_EQ(control_->steps_done.load(), 200);

  // The stream told the story: running → paused → running → succeeded, as job events.
  std::vector<WsMessage> seen;
  (void)ws.read_until(
      [](const nlohmann::json& e) { return e.at("type") == "job" && e.at("state") == "succeeded"; },
      seen);
  std::vector<std::string> states;
  for (const auto& m : seen) {
    if (m.binary) continue;
    const auto e = m.json();
    if (e.at("type") == "job") states.push_back(e.at("state"));
  }
  EXPECT_EQ(states,
            (std::vector<std::string>{"queued", "running", "paused", "running", "succeeded"}));

  EXPECT_EQ(post(id, "pause").status, 409);
  EXPECT_EQ(post(id, "resume").status, 409);
  EXPECT_EQ(http_request(port_, "GET", "/v1/jobs/" + id + ":pause").status, 405);
  EXPECT_EQ(post(id, "sleep").status, 404);
}

TEST_F(PauseTest, AQueuedJobIsHeldInTheQueueUntilResumed) {
  control_->gate_open = false;
  start(stepping_options());
  const std::string first = running_job();  // holds the only worker at the gate later
  const std::string second = submit_job(port_).json().at("id");
  const auto p = post(second, "pause");
  ASSERT_EQ(p.status, 200) << p.body;
  EXPECT_EQ(p.json().at("state"), "paused");
  control_->gate_open = true;
  EXPECT_EQ(wait_for_state(port_, first, "succeeded").at("state"), "succeeded");
  std::this_thread::sleep_for(200ms);
  // The worker is free, but the paused job was passed over.
  EXPECT_EQ(http_request(port_, "GET", "/v1/jobs/" + second).json().at("state"), "paused");
  const auto r = post(second, "resume");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.json().at("state"), "queued");
  EXPECT_EQ(wait_for_state(port_, second, "succeeded").at("state"), "succeeded");
  // Resuming a job that is not paused changes nothing and is not an error... unless finished.
  EXPECT_EQ(post(second, "resume").status, 409);
}

TEST_F(PauseTest, CancelWhilePausedCancelsTheJob) {
  start(stepping_options());
  const std::string id = running_job();
  (void)post(id, "pause");
  ASSERT_EQ(wait_for_state(port_, id, "paused").at("state"), "paused");
  const auto c = post(id, "cancel");
  EXPECT_EQ(c.status, 202) << c.body;
  const auto end = wait_for_state(port_, id, "cancelled");
  EXPECT_EQ(end.at("state"), "cancelled");
  EXPECT_LT(control_->steps_done.load(), 200);
  EXPECT_EQ(control_->gated_runs.load(), 0);
}

TEST_F(PauseTest, AJobPausedWhenTheServerStopsIsStillPausedAfterARestart) {
  start(stepping_options());
  const std::string id = running_job();
  (void)post(id, "pause");
  ASSERT_EQ(wait_for_state(port_, id, "paused").at("state"), "paused");
  stop();
  start(stepping_options());
  std::this_thread::sleep_for(200ms);
  const auto after = http_request(port_, "GET", "/v1/jobs/" + id).json();
  EXPECT_EQ(after.at("state"), "paused") << after.dump();
  const int steps_before = control_->steps_done.load();
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(control_->steps_done.load(), steps_before);
  EXPECT_EQ(post(id, "resume").status, 200);
  EXPECT_EQ(wait_for_state(port_, id, "succeeded").at("state"), "succeeded");
  // The stage interrupted mid-way ran again from its start (a stage is the unit of resumption).
  EXPECT_EQ(control_->steps_done.load(), steps_before + 200);
}

}  // namespace
}  // namespace easel::server::testing
