#include <gtest/gtest.h>

#include "easel/protocol/event.hpp"
#include "easel/protocol/job.hpp"
#include "easel/protocol/problem.hpp"

namespace easel::protocol {
namespace {

TEST(JobJson, RoundTripsEveryFieldAndAddsLinks) {
  Job job;
  job.id = "0123abcd";
  job.state = JobState::running;
  job.stage = "segment";
  job.stage_index = 5;
  job.stage_count = 9;
  job.progress = 0.5;
  job.eta_seconds = 12.5;
  job.created = "2026-01-01T00:00:00Z";
  job.updated = "2026-01-01T00:00:01Z";
  job.artifacts = {"left.png", "mask.png"};
  job.last_seq = 42;
  const nlohmann::json j = job;
  EXPECT_EQ(j.at("links").at("events"), "/v1/jobs/0123abcd/events");
  EXPECT_EQ(j.at("state"), "running");
  const Job back = j.get<Job>();
  EXPECT_EQ(back.id, job.id);
  EXPECT_EQ(back.state, job.state);
  EXPECT_EQ(back.stage_index, 5);
  EXPECT_EQ(back.artifacts, job.artifacts);
  ASSERT_TRUE(back.eta_seconds.has_value());
  EXPECT_DOUBLE_EQ(*back.eta_seconds, 12.5);
  EXPECT_EQ(back.last_seq, 42U);
  EXPECT_TRUE(back.error.empty());
}

TEST(JobJson, AnArmAlarmTravelsWithTheJobAndItsEvent) {
  Job job;
  job.id = "0123abcd";
  job.state = JobState::failed;
  job.error = "stage 'paint': …";
  job.alarm = "the arm may still be moving: check the pendant";
  const nlohmann::json j = job;
  EXPECT_EQ(j.at("alarm"), job.alarm);
  EXPECT_EQ(j.get<Job>().alarm, job.alarm);
  EXPECT_FALSE(nlohmann::json(Job{}).contains("alarm"));  // absent, not empty, when none
  Event e;
  e.seq = 7;
  e.job = job.id;
  e.time = "2026-01-01T00:00:00Z";
  e.data = JobEventData{job.state, job.error, job.alarm, ""};
  const nlohmann::json ej = e;
  EXPECT_EQ(ej.at("alarm"), job.alarm);
  EXPECT_EQ(std::get<JobEventData>(ej.get<Event>().data).alarm, job.alarm);
}

TEST(JobJson, NothingPaintedIsCarriedWhenSetAndAbsentOtherwise) {
  Job job;
  job.id = "0123456789abcdef";
  job.state = JobState::succeeded;
  job.nothing_painted = "stage 'background' was skipped: no pair";
  const nlohmann::json j = job;
  EXPECT_EQ(j.at("nothing_painted"), job.nothing_painted);
  EXPECT_EQ(j.get<Job>().nothing_painted, job.nothing_painted);
  EXPECT_FALSE(nlohmann::json(Job{}).contains("nothing_painted"));
  Event e;
  e.seq = 8;
  e.job = job.id;
  e.time = "2026-01-01T00:00:00Z";
  e.data = JobEventData{job.state, "", "", job.nothing_painted};
  const nlohmann::json ej = e;
  EXPECT_EQ(ej.at("nothing_painted"), job.nothing_painted);
  EXPECT_EQ(std::get<JobEventData>(ej.get<Event>().data).nothing_painted, job.nothing_painted);
}

TEST(JobJson, RejectsUnknownStateNamingIt) {
  nlohmann::json j = Job{};
  j["state"] = "sleeping";
  try {
    (void)j.get<Job>();
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sleeping"), std::string::npos);
  }
}

TEST(JobJson, RejectsMissingField) {
  nlohmann::json j = Job{};
  j.erase("progress");
  EXPECT_THROW((void)j.get<Job>(), nlohmann::json::exception);
}

TEST(JobState, TerminalStates) {
  EXPECT_FALSE(is_terminal(JobState::queued));
  EXPECT_FALSE(is_terminal(JobState::running));
  EXPECT_TRUE(is_terminal(JobState::succeeded));
  EXPECT_TRUE(is_terminal(JobState::interrupted));
  EXPECT_FALSE(is_terminal(JobState::paused));
  EXPECT_FALSE(is_terminal(JobState::awaiting_canvas));
  for (const char* s : {"queued", "running", "paused", "succeeded", "failed", "cancelled",
                        "interrupted", "awaiting-canvas"}) {
    EXPECT_STREQ(to_string(job_state_from_string(s)), s);
  }
}

TEST(EventJson, EveryTypeRoundTrips) {
  const std::vector<EventData> all = {
      StageEventData{"plan", 3, 9, "succeeded", 12.0, {"strokes.json"}, ""},
      ProgressEventData{"plan", 0.25, 0.4, "routing"},
      LogEventData{"info", "hello"},
      JobEventData{JobState::failed, "stage 'plan': boom", "", ""},
      JobEventData{JobState::succeeded, "", "", "stage 'background' was skipped: no pair"},
      SnapshotEventData{"paint", 1234, 64, 48},
      ResyncEventData{17, "older events were discarded"},
      ArmEventData{"executing",
                   12,
                   11,
                   667,
                   {0.1, -1.2, 1.5, -0.3, 1.57, 0.0},
                   {400.5, -12.0, 90.25},
                   {3.14, 0.0, 0.01},
                   0.31},
      CanvasRequestedEventData{1, "post a photo", 600.0},
      CanvasReceivedEventData{1, 1280, 960, 0.4},
      CaptureEventData{"started", "", "dir:left+dir:right", true, ""},
      CaptureEventData{"done", "c1", "dir:left+dir:right", false, ""},
      CaptureEventData{"failed", "", "v4l2:/dev/video99", false, "no such device"},
  };
  std::uint64_t seq = 1;
  for (const auto& data : all) {
    const Event e{seq++, "job1", "2026-01-01T00:00:00.000Z", data};
    const nlohmann::json j = e;
    EXPECT_EQ(j.at("type"), event_type(data));
    const Event back = j.get<Event>();
    EXPECT_EQ(back.seq, e.seq);
    EXPECT_EQ(back.data.index(), data.index());
    if (const auto* capture = std::get_if<CaptureEventData>(&data)) {
      EXPECT_EQ(j.at("type"), "capture-" + capture->phase);
    }
    EXPECT_EQ(nlohmann::json(back), j);
  }
}

TEST(EventJson, RejectsUnknownTypeAndMissingFields) {
  nlohmann::json j = Event{1, "j", "t", LogEventData{"info", "x"}};
  j["type"] = "telepathy";
  EXPECT_THROW((void)j.get<Event>(), std::invalid_argument);
  nlohmann::json k = Event{1, "j", "t", StageEventData{}};
  k.erase("status");
  EXPECT_THROW((void)k.get<Event>(), nlohmann::json::exception);
}

TEST(EventJson, ArmEventsHaveTheDashboardsShape) {
  const Event e{
      7, "job1", "2026-01-01T00:00:00.000Z",
      ArmEventData{"paused", -1, 11, 667, {0.5, 1.0}, {1.0, 2.0, 3.0}, {0.0, 0.1, 0.2}, 0.31}};
  const nlohmann::json j = e;
  EXPECT_EQ(j, nlohmann::json::parse(R"({"seq":7,"job":"job1","time":"2026-01-01T00:00:00.000Z",
      "type":"arm","state":"paused","stroke":-1,"strokes_done":11,"strokes_total":667,
      "joints":[0.5,1.0],"tool_mm":[1.0,2.0,3.0],"tool_rotation":[0.0,0.1,0.2],"force_n":0.31})"));
  nlohmann::json short_tool = j;
  short_tool["tool_mm"] = {1.0, 2.0};
  EXPECT_THROW((void)short_tool.get<Event>(), nlohmann::json::type_error);
  nlohmann::json fractional = j;
  fractional["strokes_done"] = 1.5;
  EXPECT_THROW((void)fractional.get<Event>(), nlohmann::json::type_error);
  nlohmann::json missing = j;
  missing.erase("joints");
  EXPECT_THROW((void)missing.get<Event>(), nlohmann::json::exception);
}

// Integer fields must be JSON integers that fit: a float was cast (1e300 to int is undefined
// behaviour; found by fuzz/protocol_fuzz.cpp).
TEST(WireIntegers, RejectFractionsAndOutOfRangeValues) {
  nlohmann::json stage = Event{1, "j", "t", StageEventData{"plan", 1, 9, "ok", 1.0, {}, ""}};
  stage["index"] = 1e300;
  EXPECT_THROW((void)stage.get<Event>(), nlohmann::json::type_error);
  stage["index"] = 2.5;
  EXPECT_THROW((void)stage.get<Event>(), nlohmann::json::type_error);
  stage["index"] = 4294967296LL;
  EXPECT_THROW((void)stage.get<Event>(), nlohmann::json::out_of_range);
  stage["index"] = 3;
  EXPECT_EQ(std::get<StageEventData>(stage.get<Event>().data).index, 3);

  nlohmann::json job = Job{};
  job["last_seq"] = -1;
  EXPECT_THROW((void)job.get<Job>(), nlohmann::json::out_of_range);
  job["last_seq"] = -1.5;
  EXPECT_THROW((void)job.get<Job>(), nlohmann::json::type_error);

  nlohmann::json problem = make_problem(422, "x", "X", "");
  problem["status"] = 422.0;
  EXPECT_THROW((void)problem.get<Problem>(), nlohmann::json::type_error);
}

TEST(ProblemJson, FollowsRfc9457) {
  Problem p = make_problem(413, "body-too-large", "Request body too large", "limit is 10 bytes");
  p.instance = "/v1/jobs";
  p.errors.push_back({"left", "too big"});
  const nlohmann::json j = p;
  EXPECT_EQ(j.at("type"), "/problems/body-too-large");
  EXPECT_EQ(j.at("status"), 413);
  EXPECT_EQ(j.at("errors").at(0).at("field"), "left");
  const Problem back = j.get<Problem>();
  EXPECT_EQ(back.detail, p.detail);
  EXPECT_EQ(back.errors.size(), 1U);
  // RFC 9457 §3.1.1: an absent type means about:blank.
  const Problem minimal = nlohmann::json{{"title", "Not Found"}, {"status", 404}}.get<Problem>();
  EXPECT_EQ(minimal.type, "about:blank");
  EXPECT_FALSE(nlohmann::json(minimal).contains("errors"));
}

}  // namespace
}  // namespace easel::protocol
