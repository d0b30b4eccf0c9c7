// Pause, resume and cancel of a running job through JobControl: at stage boundaries and at the
// checkpoints a stage calls between its steps.

#include "easel/pipeline/job_control.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "easel/pipeline/job.hpp"
#include "easel/pipeline/job_directory.hpp"
#include "easel/pipeline/params.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::pipeline {
namespace {

using namespace std::chrono_literals;

// Calls ctx.checkpoint() between `steps` steps and counts the steps it completed.
class SteppingStage final : public Stage {
 public:
  SteppingStage(std::string name, std::atomic<int>* steps_done, int steps)
      : name_(std::move(name)), steps_done_(steps_done), steps_(steps) {}
  [[nodiscard]] std::string name() const override { return name_; }
  nlohmann::json configure(const nlohmann::json& section) override {
    ParamReader r(section, name());
    r.finish();
    return r.resolved();
  }
  void run(StageContext& ctx) override {
    for (int i = 0; i < steps_; ++i) {
      ctx.checkpoint();
      std::this_thread::sleep_for(2ms);
      ++*steps_done_;
    }
    ctx.write_text(name_ + ".txt", "done\n");
  }

 private:
  std::string name_;
  std::atomic<int>* steps_done_;
  int steps_;
};

struct PauseRecorder final : Observer {
  std::mutex mutex;
  std::vector<std::string> pauses;  // "stage:paused" / "stage:resumed"
  void on_pause(const std::string& stage, bool paused) override {
    const std::lock_guard lock(mutex);
    pauses.push_back(stage + (paused ? ":paused" : ":resumed"));
  }
  std::vector<std::string> seen() {
    const std::lock_guard lock(mutex);
    return pauses;
  }
};

bool eventually(const std::function<bool()>& condition) {
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(1ms);
  }
  return condition();
}

class JobControlTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cv::imwrite((tmp / "l.png").string(), cv::Mat(16, 16, CV_8UC3, cv::Scalar(1, 2, 3)));
    inputs.left = inputs.right = tmp / "l.png";
    stages.push_back(std::make_unique<SteppingStage>("first", &first_steps, 200));
    stages.push_back(std::make_unique<SteppingStage>("second", &second_steps, 5));
    run.control = &control;
  }
  std::thread start(JobResult& result) {
    return std::thread(
        [this, &result] { result = run_job(inputs, stages, tmp / "job", recorder, run); });
  }

  testing::ScratchDir tmp;
  JobInputs inputs;
  StageList stages;
  std::atomic<int> first_steps{0};
  std::atomic<int> second_steps{0};
  JobControl control;
  RunOptions run;
  PauseRecorder recorder;
};

TEST(JobControl, StateTransitions) {
  JobControl c;
  EXPECT_FALSE(c.paused());
  EXPECT_FALSE(c.resume());  // nothing to resume
  EXPECT_TRUE(c.request_pause());
  EXPECT_FALSE(c.request_pause());  // idempotent
  EXPECT_TRUE(c.paused());
  EXPECT_TRUE(c.resume());
  EXPECT_FALSE(c.paused());
  EXPECT_TRUE(c.wait_while_paused());  // not paused: returns at once
  c.request_cancel();
  EXPECT_TRUE(c.cancelled());
  EXPECT_FALSE(c.request_pause());  // a cancelled job is not paused any more
  EXPECT_FALSE(c.wait_while_paused());
}

TEST_F(JobControlTest, PauseHoldsAStageAtACheckpointAndResumeFinishesIt) {
  JobResult result;
  auto worker = start(result);
  ASSERT_TRUE(eventually([&] { return first_steps.load() >= 3; }));
  ASSERT_TRUE(control.request_pause());
  ASSERT_TRUE(eventually([&] { return control.waiting(); }));
  const int held_at = first_steps.load();
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(first_steps.load(), held_at);  // no step ran while paused
  EXPECT_LT(held_at, 200);
  EXPECT_EQ(recorder.seen(), std::vector<std::string>{"first:paused"});
  EXPECT_TRUE(control.resume());
  worker.join();
  EXPECT_TRUE(result.succeeded()) << result.error;
  EXPECT_EQ(first_steps.load(), 200);
  EXPECT_EQ(second_steps.load(), 5);
  EXPECT_EQ(recorder.seen(), (std::vector<std::string>{"first:paused", "first:resumed"}));
}

TEST_F(JobControlTest, CancelWhilePausedStopsTheJobAsCancelled) {
  JobResult result;
  auto worker = start(result);
  ASSERT_TRUE(eventually([&] { return first_steps.load() >= 1; }));
  control.request_pause();
  ASSERT_TRUE(eventually([&] { return control.waiting(); }));
  control.request_cancel();
  worker.join();
  EXPECT_FALSE(result.succeeded());
  EXPECT_EQ(result.manifest.state, ManifestState::cancelled);
  EXPECT_NE(result.error.find("while paused"), std::string::npos) << result.error;
  EXPECT_EQ(second_steps.load(), 0);
  // The interrupted stage is not recorded as finished, so a resumed run redoes it.
  EXPECT_EQ(result.manifest.stages[1].status, StageState::cancelled);
}

TEST_F(JobControlTest, APausedStageBoundaryHoldsBeforeTheNextStage) {
  // Stages without checkpoints still pause: before the next stage starts.
  control.request_pause();
  JobResult result;
  auto worker = start(result);
  ASSERT_TRUE(eventually([&] { return control.waiting(); }));
  EXPECT_EQ(recorder.seen(), std::vector<std::string>{"ingest:paused"});
  EXPECT_EQ(first_steps.load(), 0);
  control.resume();
  worker.join();
  EXPECT_TRUE(result.succeeded()) << result.error;
}

// The one cancellation token, asked while a stage runs (not paused): the stage stops at its next
// checkpoint.
TEST_F(JobControlTest, ACancelStopsARunningStageAtItsNextCheckpoint) {
  JobResult result;
  auto worker = start(result);
  ASSERT_TRUE(eventually([&] { return first_steps.load() >= 2; }));
  control.request_cancel();
  worker.join();
  EXPECT_EQ(result.manifest.state, ManifestState::cancelled);
  EXPECT_EQ(result.manifest.stages[1].status, StageState::cancelled);
  EXPECT_LT(first_steps.load(), 200);
}

}  // namespace
}  // namespace easel::pipeline
