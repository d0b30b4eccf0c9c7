#pragma once
// Stages for the server tests: they emit progress, snapshots and artifacts like real ones, and one
// can be held at a gate so a test decides when a job moves on (restart mid-job, a full queue).

#include <atomic>
#include <chrono>
#include <memory>
#include <opencv2/core.hpp>
#include <thread>

#include "easel/pipeline/stage.hpp"
#include "easel/server/options.hpp"

namespace easel::server::testing {

struct StageControl {
  std::atomic<bool> gate_open{true};
  std::atomic<int> gated_runs{0};
  std::atomic<int> sketch_runs{0};
  std::atomic<int> steps_done{0};
};

/// Writes sketch.png and sketch.json, reporting progress and a snapshot per step.
class SketchStage final : public pipeline::Stage {
 public:
  explicit SketchStage(std::shared_ptr<StageControl> c) : control_(std::move(c)) {}
  [[nodiscard]] std::string name() const override { return "sketch"; }
  nlohmann::json configure(const nlohmann::json& section) override {
    if (!section.is_null()) {
      if (!section.is_object()) throw std::invalid_argument("sketch: must be an object");
      for (const auto& item : section.items()) {
        if (item.key() != "steps")
          throw std::invalid_argument("sketch." + item.key() + ": unknown");
        steps_ = item.value().get<int>();
      }
    }
    return {{"steps", steps_}};
  }
  void run(pipeline::StageContext& ctx) override {
    ++control_->sketch_runs;
    const cv::Mat left = ctx.dir().read_image("left.png");
    cv::Mat canvas(left.size(), CV_8UC3, cv::Scalar(255, 255, 255));
    for (int i = 1; i <= steps_; ++i) {
      canvas.rowRange(0, canvas.rows * i / steps_).setTo(cv::Scalar(0, 0, 255 - 20 * i));
      ctx.progress(static_cast<double>(i) / steps_, "step " + std::to_string(i));
      ctx.snapshot(canvas);
      std::this_thread::sleep_for(std::chrono::milliseconds(15));
    }
    ctx.write_image("sketch.png", canvas);
    ctx.write_json("sketch.json", {{"steps", steps_}});
  }

 private:
  std::shared_ptr<StageControl> control_;
  int steps_ = 4;
};

/// Waits (up to 20 s) for the gate to open, then writes gated.txt.
class GatedStage final : public pipeline::Stage {
 public:
  explicit GatedStage(std::shared_ptr<StageControl> c) : control_(std::move(c)) {}
  [[nodiscard]] std::string name() const override { return "gated"; }
  nlohmann::json configure(const nlohmann::json&) override { return nlohmann::json::object(); }
  void run(pipeline::StageContext& ctx) override {
    ++control_->gated_runs;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!control_->gate_open.load() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ctx.write_text("gated.txt", "passed the gate\n");
  }

 private:
  std::shared_ptr<StageControl> control_;
};

/// Writes summary.json.
class SummaryStage final : public pipeline::Stage {
 public:
  [[nodiscard]] std::string name() const override { return "summary"; }
  nlohmann::json configure(const nlohmann::json&) override { return nlohmann::json::object(); }
  void run(pipeline::StageContext& ctx) override { ctx.write_json("summary.json", {{"ok", true}}); }
};

/// Like a painting stage: `steps` short steps with a checkpoint before each (pause and cancel
/// act between them). Counts the steps done in StageControl::steps_done.
class SteppingStage final : public pipeline::Stage {
 public:
  explicit SteppingStage(std::shared_ptr<StageControl> c) : control_(std::move(c)) {}
  [[nodiscard]] std::string name() const override { return "strokes"; }
  nlohmann::json configure(const nlohmann::json& section) override {
    if (section.is_object() && section.contains("steps")) steps_ = section.at("steps").get<int>();
    return {{"steps", steps_}};
  }
  void run(pipeline::StageContext& ctx) override {
    for (int i = 0; i < steps_; ++i) {
      ctx.checkpoint();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      ++control_->steps_done;
      ctx.progress(static_cast<double>(i + 1) / steps_);
    }
    ctx.write_text("strokes.txt", std::to_string(steps_) + " steps\n");
  }

 private:
  std::shared_ptr<StageControl> control_;
  int steps_ = 200;
};

/// Floods the event stream: `events` progress events with a message of `bytes` bytes each, about
/// 12 MB/s (slow-client tests: a client that reads keeps up, one that does not read falls behind).
class NoisyStage final : public pipeline::Stage {
 public:
  [[nodiscard]] std::string name() const override { return "noisy"; }
  nlohmann::json configure(const nlohmann::json& section) override {
    if (section.is_object()) {
      events_ = section.value("events", events_);
      bytes_ = section.value("bytes", bytes_);
    }
    return {{"events", events_}, {"bytes", bytes_}};
  }
  void run(pipeline::StageContext& ctx) override {
    const std::string filler(static_cast<std::size_t>(bytes_), 'x');
    for (int i = 0; i < events_; ++i) {
      ctx.progress(static_cast<double>(i + 1) / events_, filler);
      if (i % 10 == 9) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ctx.write_text("noisy.txt", "done\n");
  }

 private:
  int events_ = 4000;
  int bytes_ = 1000;
};

inline StageFactory noisy_stages(const std::shared_ptr<StageControl>& control) {
  return [control] {
    pipeline::StageList list;
    list.push_back(std::make_unique<GatedStage>(control));
    list.push_back(std::make_unique<NoisyStage>());
    return list;
  };
}

/// stepping, then gated: pause and resume tests.
inline StageFactory stepping_stages(const std::shared_ptr<StageControl>& control) {
  return [control] {
    pipeline::StageList list;
    list.push_back(std::make_unique<SteppingStage>(control));
    list.push_back(std::make_unique<GatedStage>(control));
    return list;
  };
}

inline StageFactory test_stages(const std::shared_ptr<StageControl>& control) {
  return [control] {
    pipeline::StageList list;
    list.push_back(std::make_unique<SketchStage>(control));
    list.push_back(std::make_unique<GatedStage>(control));
    list.push_back(std::make_unique<SummaryStage>());
    return list;
  };
}

}  // namespace easel::server::testing
