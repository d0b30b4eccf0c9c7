#include "easel/pipeline/manifest.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace easel::pipeline {
namespace {

Manifest every_field() {
  Manifest m;
  m.state = ManifestState::succeeded;
  m.created = "2026-12-24T10:00:00Z";
  m.finished = "2026-12-24T10:01:00Z";
  m.easel_version = "1.2.3";
  m.opencv_version = "4.6.0";
  m.inputs = {{"left", {{"fingerprint", "0123456789abcdef"}, {"bytes", 10}}}};
  m.parameters = {{"plan", {{"k_region", 2.5}}}};
  m.arm = "sim";
  m.parent = "job-7";
  m.alarm = "protective stop";
  m.painted = false;
  m.nothing_painted = "the plan has no strokes";
  StageRecord ingest = StageRecord::of("ingest", StageState::succeeded);
  ingest.started = "2026-12-24T10:00:01Z";
  ingest.ms = 12.5;
  ingest.io_ms = IoSpent{1, 2, 3};
  ingest.artifacts = {"left.png", "right.png"};
  ingest.reused_from = "job-7";
  StageRecord background = StageRecord::of("background", StageState::skipped);
  background.reason = "no empty scene";
  StageRecord plan = StageRecord::of("plan", StageState::failed);
  plan.ms = 3;
  plan.artifacts = {"strokes.json"};
  plan.metrics = {{"strokes", 0}};
  plan.error = "no strokes";
  m.stages = {ingest, background, plan, StageRecord::of("paint")};
  return m;
}

TEST(Manifest, EveryFieldSurvivesTheFile) {
  const Manifest m = every_field();
  EXPECT_EQ(manifest_from_json(to_json(m)), m);
  const nlohmann::json j = to_json(m);
  EXPECT_EQ(j["format"], "easel-job-manifest/1");
  EXPECT_EQ(j["state"], "succeeded");
  EXPECT_EQ(j["stages"][1]["status"], "skipped");
  EXPECT_EQ(j["stages"][1]["artifacts"], nlohmann::json::array()) << "a finished stage lists them";
  EXPECT_FALSE(j["stages"][3].contains("artifacts")) << "a pending one does not";
  EXPECT_EQ(j["stages"][0]["io_ms"], (nlohmann::json{{"encode", 1}, {"write", 2}, {"read", 3}}));
  EXPECT_EQ(m.stage("plan")->error, "no strokes");
  EXPECT_EQ(m.stage("orientation"), nullptr);
}

TEST(Manifest, OptionalFieldsAreLeftOutAndTheArmDefaultsToTheModel) {
  Manifest empty;
  empty.created = "2026-12-24T10:00:00Z";
  nlohmann::json j = to_json(empty);
  for (const char* absent :
       {"finished", "parent", "error", "alarm", "painted", "nothing_painted"}) {
    EXPECT_FALSE(j.contains(absent)) << absent;
  }
  j.erase("arm");  // written before the arm was recorded
  EXPECT_EQ(manifest_from_json(j).arm, "model");
}

TEST(Manifest, ADamagedOrForeignFileIsRefusedNamingWhere) {
  const auto refusal = [](const auto& change) {
    nlohmann::json j = to_json(every_field());
    change(j);
    try {
      (void)manifest_from_json(j);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const auto has = [](const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
  };
  EXPECT_TRUE(has(refusal([](auto& j) { j["format"] = "easel-job-manifest/2"; }), "format"));
  EXPECT_TRUE(has(refusal([](auto& j) { j["state"] = "done"; }), "'state' must be one of"));
  EXPECT_TRUE(has(refusal([](auto& j) { j["stages"][2]["status"] = 3; }), "stages[2]"));
  EXPECT_TRUE(has(refusal([](auto& j) { j["stages"][0]["ms"] = "12"; }), "'ms'"));
  EXPECT_TRUE(has(refusal([](auto& j) { j["stages"][0]["artifacts"] = {1}; }), "'artifacts'"));
  EXPECT_TRUE(has(refusal([](auto& j) { j["stages"][0]["io_ms"].erase("read"); }), "'read'"));
  EXPECT_TRUE(has(refusal([](auto& j) { j["extra"] = 1; }), "unknown field 'extra'"));
  EXPECT_TRUE(has(refusal([](auto& j) { j["inputs"] = nlohmann::json::array(); }), "'inputs'"));
  EXPECT_TRUE(has(refusal([](auto& j) { j.erase("stages"); }), "missing field 'stages'"));
  EXPECT_TRUE(has(refusal([](auto& j) { j = nlohmann::json::array(); }), "expected an object"));
}

TEST(Manifest, StatesHaveTheirWords) {
  EXPECT_EQ(to_string(StageState::cancelled), "cancelled");
  EXPECT_EQ(to_string(ManifestState::running), "running");
  EXPECT_TRUE(StageRecord::of("a", StageState::skipped).finished());
  EXPECT_FALSE(StageRecord::of("a", StageState::cancelled).finished());
}

}  // namespace
}  // namespace easel::pipeline
