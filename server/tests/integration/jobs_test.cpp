// Jobs over real sockets: submit, follow the WebSocket to the end, fetch artifacts; idempotency;
// cancel; a full queue.

#include <set>
#include <thread>

#include "server_fixture.hpp"

namespace easel::server::testing {
namespace {

TEST_F(ServerTest, HealthAndRobotAnswer) {
  start();
  const auto h = http_request(port_, "GET", "/healthz");
  EXPECT_EQ(h.status, 200);
  EXPECT_EQ(h.json().at("status"), "ok");
  const auto r = http_request(port_, "GET", "/v1/robot");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.json().at("connected"), false);
  EXPECT_NE(r.json().at("detail").get<std::string>().find("no arm driver"), std::string::npos);
}

TEST_F(ServerTest, SubmitFollowEventsAndFetchArtifacts) {
  start();
  const auto sub = submit_job(port_, R"({"sketch": {"steps": 6}})");
  ASSERT_EQ(sub.status, 202) << sub.body;
  const std::string id = sub.json().at("id");
  EXPECT_EQ(sub.header("location"), "/v1/jobs/" + id);

  WsClient ws(port_, "/v1/jobs/" + id + "/events?since=0");
  std::vector<WsMessage> seen;
  const auto last = ws.read_until(
      [](const nlohmann::json& e) {
        return e.at("type") == "job" && (e.at("state") == "succeeded" || e.at("state") == "failed");
      },
      seen);
  EXPECT_EQ(last.at("state"), "succeeded");

  std::uint64_t prev = 0;
  std::vector<std::string> finished_stages;
  int progress = 0;
  int snapshots = 0;
  for (std::size_t i = 0; i < seen.size(); ++i) {
    if (seen[i].binary) continue;
    const auto e = seen[i].json();
    EXPECT_GT(e.at("seq").get<std::uint64_t>(), prev);
    prev = e.at("seq");
    EXPECT_EQ(e.at("job"), id);
    if (e.at("type") == "stage" && e.at("status") == "succeeded")
      finished_stages.push_back(e.at("stage"));
    if (e.at("type") == "progress") ++progress;
    if (e.at("type") == "snapshot") {
      ++snapshots;
      ASSERT_LT(i + 1, seen.size());
      ASSERT_TRUE(seen[i + 1].binary);  // the PNG follows its event
      EXPECT_EQ(seen[i + 1].data.size(), e.at("bytes").get<std::size_t>());
      EXPECT_EQ(seen[i + 1].data.substr(1, 3), "PNG");
    }
  }
  EXPECT_EQ(finished_stages, (std::vector<std::string>{"ingest", "sketch", "gated", "summary"}));
  EXPECT_EQ(progress, 6);
  EXPECT_GE(snapshots, 1);

  const auto job = http_request(port_, "GET", "/v1/jobs/" + id).json();
  EXPECT_EQ(job.at("state"), "succeeded");
  EXPECT_DOUBLE_EQ(job.at("progress").get<double>(), 1.0);
  for (const auto& name : job.at("artifacts")) {
    const auto a =
        http_request(port_, "GET", "/v1/jobs/" + id + "/artifacts/" + name.get<std::string>());
    EXPECT_EQ(a.status, 200) << name;
    EXPECT_FALSE(a.body.empty()) << name;
  }
  const auto png = http_request(port_, "GET", "/v1/jobs/" + id + "/artifacts/sketch.png");
  EXPECT_EQ(png.header("content-type"), "image/png");
  EXPECT_EQ(png.body.substr(1, 3), "PNG");
  const auto js = http_request(port_, "GET", "/v1/jobs/" + id + "/artifacts/summary.json");
  EXPECT_EQ(js.header("content-type"), "application/json");
  EXPECT_EQ(js.json().at("ok"), true);
  const auto manifest = http_request(port_, "GET", "/v1/jobs/" + id + "/artifacts/manifest.json");
  EXPECT_EQ(manifest.json().at("state"), "succeeded");

  const auto list = http_request(port_, "GET", "/v1/jobs?state=succeeded&limit=10").json();
  ASSERT_EQ(list.at("jobs").size(), 1U);
  EXPECT_EQ(list.at("jobs")[0].at("id"), id);

  // Resuming from the middle replays only what came after.
  const std::uint64_t middle = seen[seen.size() / 2].binary
                                   ? seen[seen.size() / 2 - 1].json().at("seq").get<std::uint64_t>()
                                   : seen[seen.size() / 2].json().at("seq").get<std::uint64_t>();
  WsClient again(port_, "/v1/jobs/" + id + "/events?since=" + std::to_string(middle));
  const auto first = again.read();
  ASSERT_FALSE(first.binary);
  EXPECT_GT(first.json().at("seq").get<std::uint64_t>(), middle);

  const auto metrics = http_request(port_, "GET", "/metrics");
  EXPECT_NE(metrics.body.find("easel_jobs{state=\"succeeded\"} 1"), std::string::npos);
  EXPECT_NE(metrics.body.find("easel_stage_duration_seconds_count{stage=\"sketch\"} 1"),
            std::string::npos);
}

TEST_F(ServerTest, AllJobsStreamSeesEveryJob) {
  start();
  WsClient ws(port_, "/v1/events?since=0");
  const std::string a = submit_job(port_).json().at("id");
  const std::string b = submit_job(port_).json().at("id");
  std::set<std::string> done;
  std::vector<WsMessage> seen;
  (void)ws.read_until(
      [&](const nlohmann::json& e) {
        if (e.at("type") == "job" && e.at("state") == "succeeded") done.insert(e.at("job"));
        return done.size() == 2;
      },
      seen);
  EXPECT_TRUE(done.contains(a));
  EXPECT_TRUE(done.contains(b));
}

TEST_F(ServerTest, IdempotencyKeyReplaysAndRefusesReuse) {
  start();
  const auto first = submit_job(port_, "", {{"Idempotency-Key", "\"k-1\""}});
  ASSERT_EQ(first.status, 202);
  const auto again = submit_job(port_, "", {{"Idempotency-Key", "\"k-1\""}});
  EXPECT_EQ(again.status, 202);
  EXPECT_EQ(again.json().at("id"), first.json().at("id"));
  EXPECT_EQ(again.header("idempotent-replayed"), "true");
  const auto other =
      submit_job(port_, R"({"sketch": {"steps": 2}})", {{"Idempotency-Key", "\"k-1\""}});
  EXPECT_EQ(other.status, 422);
  EXPECT_EQ(other.json().at("type"), "/problems/idempotency-key-reused");
  EXPECT_EQ(http_request(port_, "GET", "/v1/jobs").json().at("jobs").size(), 1U);
}

TEST_F(ServerTest, FullQueueAnswers429AndCancelWorks) {
  auto o = options();
  o.jobs.queue_capacity = 1;
  o.jobs.retry_after = std::chrono::seconds(7);
  control_->gate_open = false;
  start(o);
  const std::string running = submit_job(port_).json().at("id");
  const auto j = wait_for_state(port_, running, "running");
  ASSERT_EQ(j.at("state"), "running");
  const auto queued = submit_job(port_);
  ASSERT_EQ(queued.status, 202);
  const auto full = submit_job(port_);
  EXPECT_EQ(full.status, 429);
  EXPECT_EQ(full.header("retry-after"), "7");
  EXPECT_EQ(full.header("content-type"), "application/problem+json");
  EXPECT_EQ(full.json().at("type"), "/problems/queue-full");

  // A queued job is cancelled at once; a running one at its next stage boundary.
  const std::string queued_id = queued.json().at("id");
  const auto c1 = http_request(port_, "POST", "/v1/jobs/" + queued_id + ":cancel");
  EXPECT_EQ(c1.status, 200);
  EXPECT_EQ(c1.json().at("state"), "cancelled");
  const auto c2 = http_request(port_, "POST", "/v1/jobs/" + running + ":cancel");
  EXPECT_EQ(c2.status, 202);
  control_->gate_open = true;
  const auto end = wait_for_state(port_, running, "cancelled");
  EXPECT_EQ(end.at("state"), "cancelled");
  EXPECT_NE(end.at("error").get<std::string>().find("cancelled before stage"), std::string::npos);
  const auto c3 = http_request(port_, "POST", "/v1/jobs/" + running + ":cancel");
  EXPECT_EQ(c3.status, 409);
  // With the queue free again, a new job is accepted.
  EXPECT_EQ(submit_job(port_).status, 202);
}

}  // namespace
}  // namespace easel::server::testing

namespace easel::server::testing {
namespace {

// No fields: an empty body (a rerun that changes nothing).
HttpResult rerun(std::uint16_t port, const std::string& id, const std::vector<FormField>& fields) {
  if (fields.empty()) return http_request(port, "POST", "/v1/jobs/" + id + ":rerun", "");
  auto [type, body] = multipart(fields);
  return http_request(port, "POST", "/v1/jobs/" + id + ":rerun", body, {{"Content-Type", type}});
}

TEST_F(ServerTest, ARerunReusesTheParentsStagesUpToTheFirstItsChangeAffects) {
  start();
  const auto sub = submit_job(port_, R"({"sketch": {"steps": 2}})");
  ASSERT_EQ(sub.status, 202) << sub.body;
  const std::string parent = sub.json().at("id");
  (void)wait_for_state(port_, parent, "succeeded");
  ASSERT_EQ(control_->sketch_runs.load(), 1);

  // The same parameters: every stage is the parent's.
  const auto same = rerun(port_, parent, {});
  ASSERT_EQ(same.status, 202) << same.body;
  const std::string child = same.json().at("id");
  EXPECT_EQ(same.json().at("parent"), parent);
  (void)wait_for_state(port_, child, "succeeded");
  EXPECT_EQ(control_->sketch_runs.load(), 1) << "the sketch stage ran again";
  const auto manifest =
      http_request(port_, "GET", "/v1/jobs/" + child + "/artifacts/manifest.json").json();
  EXPECT_EQ(manifest.at("parent"), parent);
  for (const auto& stage : manifest.at("stages")) {
    EXPECT_EQ(stage.value("reused_from", ""), parent) << stage.dump();
  }
  EXPECT_EQ(http_request(port_, "GET", "/v1/jobs/" + child + "/artifacts/sketch.png").status, 200);

  // New parameters for the sketch stage: ingest is reused, sketch and what follows run again.
  const auto changed =
      rerun(port_, child, {{"params", R"({"sketch": {"steps": 3}})", "application/json", ""}});
  ASSERT_EQ(changed.status, 202) << changed.body;
  const std::string grandchild = changed.json().at("id");
  (void)wait_for_state(port_, grandchild, "succeeded");
  EXPECT_EQ(control_->sketch_runs.load(), 2);
  const auto m2 =
      http_request(port_, "GET", "/v1/jobs/" + grandchild + "/artifacts/manifest.json").json();
  EXPECT_EQ(m2.at("stages")[0].value("reused_from", ""), child);
  EXPECT_FALSE(m2.at("stages")[1].contains("reused_from"));
  EXPECT_EQ(m2.at("parameters").at("sketch").at("steps"), 3);
}

TEST_F(ServerTest, ARerunIsRefusedForImagesAnUnknownJobOrAJobStillRunning) {
  start();
  const auto sub = submit_job(port_, "{}");
  ASSERT_EQ(sub.status, 202) << sub.body;
  const std::string id = sub.json().at("id");
  (void)wait_for_state(port_, id, "succeeded");
  const auto images = rerun(port_, id, {{"left", synthetic_png(64, 48, 1), "image/png", "l.png"}});
  EXPECT_EQ(images.status, 422) << images.body;
  EXPECT_EQ(images.json().at("errors")[0].at("field"), "left");
  EXPECT_EQ(rerun(port_, std::string(32, 'a'), {}).status, 404);

  control_->gate_open = false;
  const auto held = submit_job(port_, "{}");
  const std::string running = held.json().at("id");
  (void)wait_for_state(port_, running, "running");
  const auto busy = rerun(port_, running, {});
  EXPECT_EQ(busy.status, 409) << busy.body;
  control_->gate_open = true;
  (void)wait_for_state(port_, running, "succeeded");
}

}  // namespace
}  // namespace easel::server::testing
