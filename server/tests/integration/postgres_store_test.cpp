// A real server with its jobs in PostgreSQL (ServerOptions::store): a job submitted over HTTP
// runs, is listed, is a row of the database, and is still there after a restart; two servers
// share its queue; a second server under a live one's name, or a store that cannot be reached,
// is refused at start; a job a real arm was painting is not taken over by another arm.

#include <unistd.h>

#include <chrono>
#include <set>
#include <thread>

#include "easel/protocol/job.hpp"
#include "easel/server/job_store.hpp"
#include "easel/testing/postgres_server.hpp"
#include "server_fixture.hpp"

namespace easel::server::testing {
namespace {

std::string database_of(const std::string& uri) {
  return uri.substr(uri.rfind('/') + 1);
}

bool lists(std::uint16_t port, const std::string& id) {
  const auto page = http_request(port, "GET", "/v1/jobs?limit=50").json();
  for (const auto& j : page.at("jobs"))
    if (j.at("id") == id) return true;
  return false;
}

TEST_F(ServerTest, RunsJobsKeptInPostgresql) {
  EASEL_REQUIRE_POSTGRES(pg);
  auto o = options();
  o.store = pg->create_database();
  const std::string db = database_of(o.store);
  start(o);
  const auto sub = submit_job(port_, R"({"sketch": {"steps": 4}})");
  ASSERT_EQ(sub.status, 202) << sub.body;
  const std::string id = sub.json().at("id");
  EXPECT_EQ(wait_for_state(port_, id, "succeeded").at("state"), "succeeded");
  EXPECT_TRUE(lists(port_, id));
  EXPECT_EQ(pg->query(db, "SELECT state FROM jobs WHERE id = '" + id + "'"), "succeeded");
  EXPECT_EQ(pg->query(db, "SELECT count(*) FROM jobs"), "1");

  stop();
  start(o);  // the job list comes back from the database
  const auto job = http_request(port_, "GET", "/v1/jobs/" + id);
  ASSERT_EQ(job.status, 200);
  EXPECT_EQ(job.json().at("state"), "succeeded");
  EXPECT_TRUE(lists(port_, id));
  const auto metrics = http_request(port_, "GET", "/metrics").body;
  EXPECT_NE(metrics.find("state=\"succeeded\"} 1"), std::string::npos) << metrics;
}

// The fixture's server as node "first" on a fresh database, with a job folder a second node can
// share; and that second node's options (its own data directory, the name "second").
class FleetTest : public ServerTest {
 protected:
  ServerOptions start_first(easel::testing::PostgresServer& pg) {
    auto o = options();
    o.store = pg.create_database();
    o.fleet.jobs_dir = scratch_.path() / "shared-jobs";
    o.fleet.node = "first";
    start(o);
    return o;
  }
  ServerOptions second_of(const ServerOptions& first) {
    auto other = first;
    other.data_dir = scratch_.path() / "other-data";
    other.fleet.node = "second";
    return other;
  }
};

// Two servers, each with its own data directory, share the database and the job directories:
// jobs submitted to one are run by both, each once, and either answers for any of them.
TEST_F(FleetTest, TwoServersOnOneDatabaseShareTheQueue) {
  EASEL_REQUIRE_POSTGRES(pg);
  const auto o = start_first(*pg);
  Server second(second_of(o));
  second.start();
  std::vector<std::string> ids;
  for (int i = 0; i < 6; ++i) {
    const auto sub = submit_job(port_, R"({"sketch": {"steps": 4}})");
    ASSERT_EQ(sub.status, 202) << sub.body;
    ids.push_back(sub.json().at("id"));
  }
  std::set<std::string> nodes;
  for (const auto& id : ids) {
    const auto job = wait_for_state(second.port(), id, "succeeded");
    EXPECT_EQ(job.at("state"), "succeeded") << id;
    nodes.insert(job.value("node", std::string()));
    EXPECT_EQ(http_request(port_, "GET", "/v1/jobs/" + id + "/artifacts/summary.json").status, 200);
  }
  for (const auto& n : nodes)
    EXPECT_TRUE(n == "first" || n == "second") << n;
  const auto listed = http_request(second.port(), "GET", "/v1/nodes").json().at("nodes");
  ASSERT_EQ(listed.size(), 2U) << listed.dump();
  EXPECT_EQ(listed[0].at("name"), "first");
  EXPECT_EQ(listed[0].at("self"), false);
  EXPECT_EQ(listed[0].at("address"), "127.0.0.1:" + std::to_string(port_));
  EXPECT_EQ(listed[1].at("name"), "second");
  EXPECT_EQ(listed[1].at("self"), true);
  EXPECT_EQ(control_->sketch_runs.load(), 6) << "each job ran once";
  const std::string db = database_of(o.store);
  EXPECT_EQ(pg->query(db, "SELECT count(*) FROM nodes"), "2");
  EXPECT_EQ(pg->query(db, "SELECT count(*) FROM jobs WHERE claimed_by IS NOT NULL"), "0");
  second.stop();
}

HttpResult submit_asking(std::uint16_t port, const std::string& field, const std::string& value) {
  auto [type, body] = multipart({{"left", synthetic_png(64, 48, 1), "image/png", "left.png"},
                                 {"right", synthetic_png(64, 48, 2), "image/png", "right.png"},
                                 {field, value, "", ""}});
  return http_request(port, "POST", "/v1/jobs", body, {{"Content-Type", type}});
}

// A job asking for a server by name, or for a kind of arm, is run only where it can be; one
// that no registered server could run is refused before it is queued, naming the field.
TEST_F(FleetTest, AJobAskingForAServerOrAnArmRunsOnlyThere) {
  EASEL_REQUIRE_POSTGRES(pg);
  const auto o = start_first(*pg);
  Server second(second_of(o));
  second.start();
  std::vector<std::string> ids;
  for (int i = 0; i < 3; ++i) {
    const auto sub = submit_asking(port_, "node", "second");
    ASSERT_EQ(sub.status, 202) << sub.body;
    EXPECT_EQ(sub.json().at("requested_node"), "second");
    ids.push_back(sub.json().at("id"));
  }
  for (const auto& id : ids) {
    const auto job = wait_for_state(port_, id, "succeeded");
    EXPECT_EQ(job.value("node", std::string()), "second") << id;
  }
  const auto model = submit_asking(second.port(), "arm", "model");
  ASSERT_EQ(model.status, 202) << model.body;
  EXPECT_EQ(wait_for_state(port_, model.json().at("id"), "succeeded").at("state"), "succeeded");
  const auto ur = submit_asking(port_, "arm", "ur");
  EXPECT_EQ(ur.status, 422) << ur.body;
  EXPECT_EQ(ur.json().at("errors")[0].at("field"), "arm") << ur.body;
  const auto nobody = submit_asking(port_, "node", "third");
  EXPECT_EQ(nobody.status, 422) << nobody.body;
  EXPECT_EQ(nobody.json().at("errors")[0].at("field"), "node") << nobody.body;
  const auto bad = submit_asking(port_, "arm", "crane");
  EXPECT_EQ(bad.status, 422) << bad.body;
  EXPECT_EQ(pg->query(database_of(o.store), "SELECT count(*) FROM jobs"), "4") << "none queued";
  second.stop();
}

// The events of one job as a client saw them: every numbered event but the latest-wins kinds
// (snapshots and arm states, which a slow client may skip), up to the job's end.
std::vector<std::string> events_of_job(WsClient& ws, const std::string& id) {
  std::vector<WsMessage> seen;
  (void)ws.read_until(
      [&](const nlohmann::json& e) {
        return e.value("job", "") == id && e.at("type") == "job" &&
               protocol::is_terminal(protocol::job_state_from_string(e.at("state")));
      },
      seen, std::chrono::seconds(30));
  std::vector<std::string> out;
  for (const auto& m : seen) {
    if (m.binary) continue;
    const auto e = m.json();
    if (e.value("job", "") != id || e.at("type") == "snapshot" || e.at("type") == "arm") continue;
    out.push_back(m.data);
  }
  return out;
}

std::uint64_t seq_of(const std::string& event) {
  return nlohmann::json::parse(event).at("seq").get<std::uint64_t>();
}

// A WebSocket client of one node sees every event of a job another node runs, in the order and
// with the numbers that node's own clients see; and `since=` on either node resumes after the
// same event.
TEST_F(FleetTest, EveryNodeStreamsEveryJobsEventsInOneOrder) {
  EASEL_REQUIRE_POSTGRES(pg);
  const auto o = start_first(*pg);
  Server second(second_of(o));
  second.start();
  WsClient here(port_, "/v1/events");
  WsClient there(second.port(), "/v1/events");
  auto [type, body] = multipart({{"left", synthetic_png(64, 48, 1), "image/png", "left.png"},
                                 {"right", synthetic_png(64, 48, 2), "image/png", "right.png"},
                                 {"params", R"({"sketch": {"steps": 6}})", "application/json", ""},
                                 {"node", "second", "", ""}});
  const auto sub = http_request(port_, "POST", "/v1/jobs", body, {{"Content-Type", type}});
  ASSERT_EQ(sub.status, 202) << sub.body;
  const std::string id = sub.json().at("id");
  const auto seen_here = events_of_job(here, id);
  const auto seen_there = events_of_job(there, id);
  EXPECT_EQ(seen_here, seen_there) << "the node running the job and the other one differ";
  ASSERT_GE(seen_here.size(), 10U);  // queued, running, stages, six progress steps, succeeded
  int progress = 0;
  for (std::size_t i = 1; i < seen_here.size(); ++i) {
    EXPECT_GT(seq_of(seen_here[i]), seq_of(seen_here[i - 1]));
    progress += nlohmann::json::parse(seen_here[i]).at("type") == "progress" ? 1 : 0;
  }
  EXPECT_EQ(progress, 6);
  EXPECT_EQ(nlohmann::json::parse(seen_here.front()).at("state"), "queued");
  EXPECT_EQ(nlohmann::json::parse(seen_here.back()).at("state"), "succeeded");
  EXPECT_EQ(wait_for_state(port_, id, "succeeded").value("node", ""), "second");

  const std::size_t mid = seen_here.size() / 2;
  const std::vector<std::string> rest(seen_here.begin() + static_cast<std::ptrdiff_t>(mid) + 1,
                                      seen_here.end());
  const std::string since =
      "/v1/jobs/" + id + "/events?since=" + std::to_string(seq_of(seen_here[mid]));
  for (const std::uint16_t port : {port_, second.port()}) {
    WsClient resumed(port, since);
    EXPECT_EQ(events_of_job(resumed, id), rest) << "port " << port;
  }
  second.stop();
}

// The address a node registers: the one it was told to advertise; else, listening on every
// interface, this host's name (what a container is reached by on its network), not 0.0.0.0.
TEST_F(ServerTest, ANodeRegistersAnAddressOthersCanUse) {
  auto o = options();
  o.fleet.address = "studio-1.example:9000";
  start(o);
  auto nodes = http_request(port_, "GET", "/v1/nodes").json().at("nodes");
  ASSERT_EQ(nodes.size(), 1U);
  EXPECT_EQ(nodes[0].at("address"), "studio-1.example:9000");
  stop();
  o.fleet.address.clear();
  o.bind_address = "0.0.0.0";
  start(o);
  nodes = http_request(port_, "GET", "/v1/nodes").json().at("nodes");
  ASSERT_EQ(nodes.size(), 1U);
  char host[256] = {};
  ASSERT_EQ(::gethostname(host, sizeof host - 1), 0);
  EXPECT_EQ(nodes[0].at("address"), std::string(host) + ":" + std::to_string(port_));
  stop();
  o.fleet.address = "two words";
  EXPECT_THROW(start(o), std::invalid_argument);
}

// A job that a node with a real arm was painting when it died: the node that takes it over does
// not paint the rest on another canvas (docs/fleet.md), it marks the job interrupted.
TEST_F(ServerTest, AJobARealArmWasPaintingIsInterruptedWhenTakenOver) {
  using namespace std::chrono_literals;
  EASEL_REQUIRE_POSTGRES(pg);
  auto o = options();
  o.store = pg->create_database();
  const std::string id = "0123456789abcdef0123456789abcdef";
  {
    const auto store = open_job_store(parse_store_uri(o.store, o.data_dir));
    StoredJob stored;
    stored.job.id = id;
    stored.job.created = stored.job.updated = "2026-12-25T00:00:00Z";
    stored.inputs = {{"left", "left.png"}, {"right", "right.png"}, {"params", {}}};
    store->insert(stored);
    store->register_node({"studio-ur", "elsewhere", "192.0.2.1:8080", "ur", ""}, 1ms);
    auto claim = store->claim("studio-ur", "ur", 1ms);
    ASSERT_TRUE(claim.has_value());
    protocol::Job& painting = claim->job.job;
    painting.state = protocol::JobState::running;
    painting.stage = "paint";
    painting.node = "studio-ur";
    store->update(painting, "studio-ur");
  }
  std::this_thread::sleep_for(50ms);  // the dead node's lease runs out
  start(o);
  const auto job = wait_for_state(port_, id, "interrupted");
  EXPECT_EQ(job.at("state"), "interrupted") << job.dump();
  EXPECT_NE(job.value("error", "").find("a canvas is physical"), std::string::npos) << job.dump();
}

TEST_F(ServerTest, AServerNamedAsALiveOneIsRefusedNamingIt) {
  EASEL_REQUIRE_POSTGRES(pg);
  auto o = options();
  o.store = pg->create_database();
  o.fleet.node = "studio";
  start(o);
  auto other = o;
  other.data_dir = scratch_.path() / "other-data";  // its own folder: only the store is shared
  try {
    Server second(other);
    second.start();
    FAIL() << "two live servers under one name";
  } catch (const StoreError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'studio'"), std::string::npos) << what;
    EXPECT_NE(what.find("127.0.0.1:" + std::to_string(port_)), std::string::npos) << what;
    EXPECT_NE(what.find(redact_store_uri(o.store)), std::string::npos) << what;
    EXPECT_EQ(what.find(pg->password()), std::string::npos) << what;
  }
}

TEST_F(ServerTest, AStoreThatCannotBeReachedIsAnErrorAtStart) {
  auto o = options();
  o.store = "postgresql://easel:hunter2@127.0.0.1:1/jobs";
  try {
    Server server(o);
    FAIL() << "started without its store";
  } catch (const StoreError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("postgresql://easel:***@127.0.0.1:1/jobs"), std::string::npos) << what;
    EXPECT_EQ(what.find("hunter2"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace easel::server::testing
