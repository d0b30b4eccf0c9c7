// Restart recovery: a job stopped mid-way by a shutdown resumes after its last finished stage on
// the next start, or is marked interrupted when resuming is switched off.

#include <algorithm>

#include "easel/server/job_store.hpp"
#include "server_fixture.hpp"

namespace easel::server::testing {
namespace {

// Starts a job, holds it in the gated stage and stops the server while it waits there.
std::string stop_mid_job(std::uint16_t& port, std::shared_ptr<StageControl>& control,
                         const std::function<void()>& stop) {
  control->gate_open = false;
  const auto sub = submit_job(port);
  EXPECT_EQ(sub.status, 202);
  const std::string id = sub.json().at("id");
  {
    WsClient ws(port, "/v1/jobs/" + id + "/events?since=0");
    std::vector<WsMessage> seen;
    (void)ws.read_until(
        [](const nlohmann::json& e) {
          return e.at("type") == "stage" && e.at("stage") == "gated" && e.at("status") == "running";
        },
        seen);
  }
  // stop() waits for the stage to finish; open the gate shortly after it started waiting.
  std::thread opener([&control] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    control->gate_open = true;
  });
  stop();
  opener.join();
  return id;
}

TEST_F(ServerTest, RestartResumesAfterTheLastFinishedStage) {
  start();
  const std::string id = stop_mid_job(port_, control_, [this] { stop(); });
  EXPECT_EQ(control_->sketch_runs.load(), 1);
  EXPECT_EQ(control_->gated_runs.load(), 1);

  start();  // same data directory
  const auto job = wait_for_state(port_, id, "succeeded");
  EXPECT_EQ(job.at("state"), "succeeded");
  // Finished stages were not run again.
  EXPECT_EQ(control_->sketch_runs.load(), 1);
  EXPECT_EQ(control_->gated_runs.load(), 1);
  const auto summary = http_request(port_, "GET", "/v1/jobs/" + id + "/artifacts/summary.json");
  EXPECT_EQ(summary.status, 200);
  // Sequence numbers keep increasing across the restart.
  EXPECT_GT(job.at("last_seq").get<std::uint64_t>(), 0U);
  const auto manifest =
      http_request(port_, "GET", "/v1/jobs/" + id + "/artifacts/manifest.json").json();
  EXPECT_EQ(manifest.at("state"), "succeeded");
}

TEST_F(ServerTest, RestartWithoutResumeMarksTheJobInterrupted) {
  start();
  const std::string id = stop_mid_job(port_, control_, [this] { stop(); });
  auto o = options();
  o.resume_interrupted_jobs = false;
  start(o);
  const auto job = http_request(port_, "GET", "/v1/jobs/" + id).json();
  EXPECT_EQ(job.at("state"), "interrupted");
  EXPECT_NE(job.at("error").get<std::string>().find("not resumed"), std::string::npos);
  EXPECT_EQ(control_->sketch_runs.load(), 1);
}

// What a SIGKILL can leave: a stage's manifest says it finished, the store's record of the job
// lists none of its artifacts yet. Either way the restarted server lists them.
void forget_stored_artifacts(const std::filesystem::path& data_dir, const std::string& id) {
  const auto store = open_job_store(parse_store_uri("", data_dir));
  auto stored = store->get(id);
  ASSERT_TRUE(stored.has_value());
  ASSERT_FALSE(stored->job.artifacts.empty());
  stored->job.artifacts.clear();
  store->update(stored->job);
}

class RestartArtifactsTest : public ServerTest {
 protected:
  std::vector<std::string> listed_after_restart(bool resume) {
    start();
    const std::string id = stop_mid_job(port_, control_, [this] { stop(); });
    forget_stored_artifacts(options().data_dir, id);
    auto o = options();
    o.resume_interrupted_jobs = resume;
    start(o);
    const auto job = resume ? wait_for_state(port_, id, "succeeded")
                            : http_request(port_, "GET", "/v1/jobs/" + id).json();
    EXPECT_EQ(job.at("state"), resume ? "succeeded" : "interrupted");
    return job.at("artifacts").get<std::vector<std::string>>();
  }
};

bool lists(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

TEST_F(RestartArtifactsTest, AResumedJobListsTheStagesFinishedBeforeTheKill) {
  const auto listed = listed_after_restart(true);
  for (const char* name : {"left.png", "right.png", "sketch.png", "sketch.json", "summary.json"})
    EXPECT_TRUE(lists(listed, name)) << name;
}

TEST_F(RestartArtifactsTest, AnInterruptedJobListsTheStagesFinishedBeforeTheKill) {
  const auto listed = listed_after_restart(false);
  for (const char* name : {"left.png", "right.png", "sketch.png", "sketch.json"})
    EXPECT_TRUE(lists(listed, name)) << name;
  EXPECT_FALSE(lists(listed, "summary.json")) << "that stage never ran";
}

TEST_F(ServerTest, NewJobsAreRefusedWhileStopping) {
  start();
  control_->gate_open = false;
  const std::string id = submit_job(port_).json().at("id");
  ASSERT_EQ(wait_for_state(port_, id, "running").at("state"), "running");
  std::thread stopper([this] { server_->stop(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  // The listener is closed by now: a new connection is refused, or answered 503 if it raced in.
  bool refused = false;
  try {
    refused = submit_job(port_).status == 503;
  } catch (const std::exception&) {
    refused = true;
  }
  EXPECT_TRUE(refused);
  control_->gate_open = true;
  stopper.join();
}

}  // namespace
}  // namespace easel::server::testing
