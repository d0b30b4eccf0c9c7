// Finished jobs beyond JobLimits::finished_jobs_in_memory leave the manager's memory and are read
// from the job store: over the API they must look exactly like the ones still in memory.

#include <string>
#include <vector>

#include "server_fixture.hpp"

namespace easel::server::testing {
namespace {

std::vector<std::string> ids_of(const HttpResult& list) {
  std::vector<std::string> ids;
  const auto body = list.json();  // not in the for: .at() of a temporary would dangle
  for (const auto& j : body.at("jobs"))
    ids.push_back(j.at("id"));
  return ids;
}

class FinishedJobsTest : public ServerTest {
 protected:
  void start_keeping(std::size_t in_memory) {
    auto o = options();
    o.jobs.finished_jobs_in_memory = in_memory;
    start(std::move(o));
  }
  /// Three jobs run one after the other to success; returns their ids, oldest first.
  std::vector<std::string> run_three() {
    std::vector<std::string> ids;
    for (int i = 0; i < 3; ++i) {
      const auto sub = submit_job(port_);
      EXPECT_EQ(sub.status, 202) << sub.body;
      ids.push_back(sub.json().at("id"));
      EXPECT_EQ(wait_for_state(port_, ids.back(), "succeeded").at("state"), "succeeded");
    }
    return ids;
  }
};

TEST_F(FinishedJobsTest, EvictedJobsAnswerLikeJobsInMemory) {
  start_keeping(1);  // only the newest finished job stays in memory
  const auto ids = run_three();
  const std::string& evicted = ids[0];
  const std::string& cached = ids[2];

  const auto old_job = http_request(port_, "GET", "/v1/jobs/" + evicted);
  ASSERT_EQ(old_job.status, 200) << old_job.body;
  const auto new_job = http_request(port_, "GET", "/v1/jobs/" + cached).json();
  EXPECT_EQ(old_job.json().at("state"), "succeeded");
  EXPECT_DOUBLE_EQ(old_job.json().at("progress").get<double>(), 1.0);
  EXPECT_EQ(old_job.json().at("artifacts"), new_job.at("artifacts"));
  EXPECT_GT(old_job.json().at("last_seq").get<std::uint64_t>(), 0U);
  // A named copy: a range-for over .at() of the temporary json() read freed memory (ASan).
  const nlohmann::json old_record = old_job.json();
  for (const auto& name : old_record.at("artifacts")) {
    const auto a =
        http_request(port_, "GET", "/v1/jobs/" + evicted + "/artifacts/" + name.get<std::string>());
    EXPECT_EQ(a.status, 200) << name;
    EXPECT_FALSE(a.body.empty()) << name;
  }

  // Newest first, through the store, with and without a state filter and a limit.
  EXPECT_EQ(ids_of(http_request(port_, "GET", "/v1/jobs")),
            (std::vector<std::string>{ids[2], ids[1], ids[0]}));
  EXPECT_EQ(ids_of(http_request(port_, "GET", "/v1/jobs?state=succeeded&limit=2")),
            (std::vector<std::string>{ids[2], ids[1]}));
  EXPECT_TRUE(ids_of(http_request(port_, "GET", "/v1/jobs?state=failed")).empty());
  const auto listed = http_request(port_, "GET", "/v1/jobs").json().at("jobs");
  EXPECT_EQ(listed[2], old_job.json());

  // Cancel, pause and resume of a finished job: the same 409 whether it is in memory or not.
  for (const char* op : {":cancel", ":pause", ":resume"}) {
    const auto a = http_request(port_, "POST", "/v1/jobs/" + evicted + op);
    const auto b = http_request(port_, "POST", "/v1/jobs/" + cached + op);
    EXPECT_EQ(a.status, 409) << op << " " << a.body;
    EXPECT_EQ(a.status, b.status) << op;
  }
  EXPECT_EQ(http_request(port_, "GET", "/v1/jobs/0123456789abcdef0123456789abcdef").status, 404);

  // Its events are still replayed from the hub (the stream checks the job exists).
  WsClient ws(port_, "/v1/jobs/" + evicted + "/events?since=0");
  std::vector<WsMessage> seen;
  const auto end = ws.read_until(
      [](const nlohmann::json& e) { return e.at("type") == "job" && e.at("state") == "succeeded"; },
      seen);
  EXPECT_EQ(end.at("job"), evicted);

  const auto metrics = http_request(port_, "GET", "/metrics");
  EXPECT_NE(metrics.body.find("easel_jobs{state=\"succeeded\"} 3"), std::string::npos)
      << metrics.body;
  EXPECT_NE(metrics.body.find("easel_jobs{state=\"queued\"} 0"), std::string::npos);
}

TEST_F(FinishedJobsTest, IdempotentReplayOfAnEvictedJob) {
  start_keeping(0);  // no finished job stays in memory
  const auto first = submit_job(port_, "", {{"Idempotency-Key", "\"evicted-key\""}});
  ASSERT_EQ(first.status, 202) << first.body;
  const std::string id = first.json().at("id");
  ASSERT_EQ(wait_for_state(port_, id, "succeeded").at("state"), "succeeded");
  const auto again = submit_job(port_, "", {{"Idempotency-Key", "\"evicted-key\""}});
  EXPECT_EQ(again.json().at("id"), id);
  EXPECT_EQ(again.json().at("state"), "succeeded");
}

TEST_F(FinishedJobsTest, HistorySurvivesARestartWithoutBeingLoaded) {
  start_keeping(1);
  const auto ids = run_three();
  stop();
  start_keeping(1);
  EXPECT_EQ(ids_of(http_request(port_, "GET", "/v1/jobs")),
            (std::vector<std::string>{ids[2], ids[1], ids[0]}));
  EXPECT_EQ(http_request(port_, "GET", "/v1/jobs/" + ids[0]).json().at("state"), "succeeded");
  // A new job after the restart still lists first.
  const std::string fresh = submit_job(port_).json().at("id");
  EXPECT_EQ(ids_of(http_request(port_, "GET", "/v1/jobs?limit=1")),
            (std::vector<std::string>{fresh}));
}

}  // namespace
}  // namespace easel::server::testing
