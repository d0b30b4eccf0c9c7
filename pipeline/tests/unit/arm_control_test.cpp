// The job's pause and cancel reach the arm while it paints a round (between strokes, or mid-stroke
// with paint.hold at_once), and the arm's state reaches the observer, thinned to at most ten
// samples a second. The simulated studio (make_arm("sim:...")) paints a small two-colour disc.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "easel/pipeline/arm.hpp"
#include "easel/pipeline/errors.hpp"
#include "easel/pipeline/job.hpp"
#include "easel/robot/testing/fake_grbl.hpp"
#include "easel/testing/disc_target.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::pipeline {
namespace {

using namespace std::chrono_literals;

std::unique_ptr<Stage> take(const std::string& name) {
  auto list = default_stages();
  for (auto& s : list) {
    if (s->name() == name) return std::move(s);
  }
  return nullptr;
}

// A two-colour disc with a plan for it, as the earlier stages would leave them.
void prepare_job(JobDirectory& dir) {
  const auto target = easel::testing::disc_target();
  dir.write_image("mask.png", target.mask);
  dir.write_image("labels.png", target.labels);
  dir.write_json("palette.json", target.palette);
  Observer quiet;
  for (const auto& [name, params] :
       {std::pair<std::string, nlohmann::json>{"orientation", nullptr},
        {"plan",
         {{"canvas_width_mm", 160.0}, {"canvas_height_mm", 120.0}, {"radii_mm", {5.0, 2.5}}}}}) {
    auto stage = take(name);
    (void)stage->configure(params);
    StageContext ctx(dir, quiet, name);
    stage->run(ctx);
  }
}

std::string sim_spec() {
  return "sim:" + (easel::testing::source_dir() / "assets/studio/scene.json").string();
}

// Counts strokes (one progress report per finished stroke), acts on the control at a chosen
// stroke, and records pauses and arm samples. Called from the job thread and the paint stage's
// helper thread.
struct Watcher final : Observer {
  JobControl* control = nullptr;
  int pause_at_stroke = -1;
  int cancel_at_stroke = -1;

  void on_progress(const std::string&, double, const std::string&) override {
    const std::lock_guard lock(mutex);
    ++strokes;
    if (strokes == pause_at_stroke) control->request_pause();
    if (strokes == cancel_at_stroke) control->request_cancel();
    changed.notify_all();
  }
  void on_pause(const std::string& stage, bool paused) override {
    const std::lock_guard lock(mutex);
    EXPECT_EQ(stage, "paint");
    pauses.push_back(paused);
    changed.notify_all();
  }
  void on_arm_state(const std::string& stage, const ArmStateEvent& e) override {
    const std::lock_guard lock(mutex);
    EXPECT_EQ(stage, "paint");
    arm.push_back(e);
    changed.notify_all();
  }
  template <class Pred>
  bool wait_for(Pred pred, std::chrono::seconds timeout = 60s) {
    std::unique_lock lock(mutex);
    return changed.wait_for(lock, timeout, [&] { return pred(); });
  }

  std::mutex mutex;
  std::condition_variable changed;
  int strokes = 0;
  std::vector<bool> pauses;
  std::vector<ArmStateEvent> arm;
};

// The simulated arm, with a gate in its state samples: at the first one that shows stroke
// `gate_stroke` under way with the brush on the canvas, `at_gate` runs on the arm's own thread and
// the arm goes no further until pause() or stop() has been called on it (or 10 s). So "the stroke
// under way" is certain whatever the speeds of the simulation and of the machine running it.
class GatedDriver final : public robot::ArmDriver {
 public:
  explicit GatedDriver(Arm& inner) : inner_(inner) {}
  robot::Status connect() override { return inner_.driver().connect(); }
  void disconnect() override { inner_.driver().disconnect(); }
  [[nodiscard]] robot::Capabilities capabilities() const override {
    return inner_.driver().capabilities();
  }
  robot::ExecutionResult execute(const planning::Trajectory& t,
                                 const robot::ExecuteCallbacks& cb) override {
    robot::ExecuteCallbacks gated = cb;
    gated.on_state = [&](const robot::ArmState& s) {
      if (every_sample) every_sample(s);
      if (!gate_passed && s.stroke == gate_stroke && brush_down(s)) {
        gate_passed = true;
        gate_state = s;
        if (at_gate) at_gate();
        std::unique_lock lock(mutex_);
        (void)called_.wait_for(lock, 10s, [&] { return calls_ > 0; });
      }
      if (cb.on_state) cb.on_state(s);
    };
    return inner_.driver().execute(t, gated);
  }
  robot::Status pause() override { return noted(inner_.driver().pause()); }
  robot::Status resume() override { return inner_.driver().resume(); }
  robot::Status stop() override { return noted(inner_.driver().stop()); }
  [[nodiscard]] robot::ArmState state() const override { return inner_.driver().state(); }

  int gate_stroke = -1;
  /// The brush is on the canvas (default: the simulated arm feels the canvas).
  std::function<bool(const robot::ArmState&)> brush_down = [](const robot::ArmState& s) {
    return std::hypot(s.wrench[0], s.wrench[1], s.wrench[2]) > 0.0;
  };
  std::function<void()> at_gate;
  std::function<void(const robot::ArmState&)> every_sample;  // optional, before the gate
  bool gate_passed = false;    // written and read on the arm's thread, read after the job
  robot::ArmState gate_state;  // the sample the gate opened at

 private:
  robot::Status noted(robot::Status s) {
    {
      const std::lock_guard lock(mutex_);
      ++calls_;
    }
    called_.notify_all();
    return s;
  }
  Arm& inner_;
  std::mutex mutex_;
  std::condition_variable called_;
  int calls_ = 0;  // pause() and stop() calls
};

class GatedArm final : public Arm {
 public:
  explicit GatedArm(std::shared_ptr<Arm> inner) : inner_(std::move(inner)), driver_(*inner_) {}
  [[nodiscard]] std::string spec() const override { return inner_->spec(); }
  [[nodiscard]] std::string driver_name() const override { return inner_->driver_name(); }
  [[nodiscard]] robot::ArmDriver& driver() override { return driver_; }
  [[nodiscard]] CanvasSource canvas_source() const override { return inner_->canvas_source(); }
  [[nodiscard]] CanvasView sense_canvas() override { return inner_->sense_canvas(); }
  [[nodiscard]] std::optional<cv::Mat> simulated_canvas() const override {
    return inner_->simulated_canvas();
  }
  void begin_job(const planning::Palette& palette) override { inner_->begin_job(palette); }
  GatedDriver& gated() { return driver_; }

 private:
  std::shared_ptr<Arm> inner_;
  GatedDriver driver_;
};

struct PaintRun {
  easel::testing::ScratchDir scratch;
  JobDirectory dir{scratch.path()};
  std::shared_ptr<Arm> arm = make_arm(sim_spec());
  JobControl control;
  Watcher watcher;
  std::unique_ptr<Stage> stage = take("paint");

  explicit PaintRun(const std::string& hold = "between_strokes") {
    prepare_job(dir);
    (void)stage->configure({{"rounds", 0}, {"hold", hold}});
    watcher.control = &control;
  }
  /// The arm gated at stroke `stroke` (GatedDriver), where `at_gate` runs.
  GatedDriver& gate(int stroke, std::function<void()> at_gate) {
    auto gated = std::make_shared<GatedArm>(arm);
    gated->gated().gate_stroke = stroke;
    gated->gated().at_gate = std::move(at_gate);
    arm = gated;
    return gated->gated();
  }
  void run() {
    StageContext ctx(dir, watcher, "paint", &control);
    ctx.set_arm(arm.get());
    stage->run(ctx);
  }
  [[nodiscard]] int planned_strokes() const {
    return static_cast<int>(dir.read_json("strokes.json")["strokes"].size());
  }
};

// Paper-white pixels of the canvas inside the disc: painted ones differ.
int painted_pixels(const cv::Mat& bgr, const cv::Mat& mask) {
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      const auto p = bgr.at<cv::Vec3b>(y, x);
      if (mask.at<unsigned char>(y, x) != 0 && (p[0] < 235 || p[1] < 235 || p[2] < 235)) ++n;
    }
  }
  return n;
}

TEST(ArmControl, APauseHoldsTheArmBetweenStrokesUntilResumed) {
  PaintRun r;
  r.watcher.pause_at_stroke = 3;
  std::exception_ptr failure;
  std::thread job([&] {
    try {
      r.run();
    } catch (...) {
      failure = std::current_exception();
    }
  });
  ASSERT_TRUE(r.watcher.wait_for([&] { return !r.watcher.pauses.empty(); }))
      << "the observer never heard the pause";
  EXPECT_TRUE(r.watcher.pauses.front());
  EXPECT_EQ(r.arm->driver().state().driver_state, robot::DriverState::paused);
  // Watchers see the held arm: the stage samples the quiet driver itself.
  EXPECT_TRUE(r.watcher.wait_for(
      [&] { return !r.watcher.arm.empty() && r.watcher.arm.back().state == "paused"; }, 10s));
  int held_at = 0;
  {
    const std::lock_guard lock(r.watcher.mutex);
    held_at = r.watcher.strokes;
  }
  EXPECT_EQ(held_at, 3) << "the pause took effect before the next stroke";
  std::this_thread::sleep_for(400ms);
  {
    const std::lock_guard lock(r.watcher.mutex);
    EXPECT_EQ(r.watcher.strokes, held_at) << "no stroke finished while paused";
    EXPECT_EQ(r.watcher.arm.back().strokes_done, held_at);
  }
  r.control.resume();
  job.join();
  ASSERT_FALSE(failure) << "the stage failed after the resume";
  EXPECT_EQ(r.watcher.pauses, (std::vector<bool>{true, false}));
  const nlohmann::json ex = r.dir.read_json("execution.json");
  EXPECT_EQ(ex["strokes_executed"], ex["strokes_planned"]);
  EXPECT_EQ(ex["strokes_planned"].get<int>(), r.planned_strokes());
  EXPECT_FALSE(ex.contains("cancelled"));
}

TEST(ArmControl, ACancelStopsTheArmBetweenStrokesAndKeepsTheCanvas) {
  PaintRun r;
  r.watcher.cancel_at_stroke = 5;
  EXPECT_THROW(r.run(), JobCancelled);
  const nlohmann::json ex = r.dir.read_json("execution.json");
  EXPECT_TRUE(ex.value("cancelled", false));
  const int executed = ex["strokes_executed"].get<int>();
  EXPECT_EQ(executed, 5) << "the stroke under way when the cancel came was finished, no more";
  EXPECT_LT(executed, r.planned_strokes());
  // What was painted stays: in canvas.png, and on the arm's own canvas.
  const cv::Mat mask = r.dir.read_image("mask.png");
  const cv::Mat canvas = r.dir.read_image("canvas.png");
  ASSERT_EQ(canvas.size(), mask.size());
  EXPECT_GT(painted_pixels(canvas, mask), 50);
  EXPECT_LT(painted_pixels(canvas, mask), cv::countNonZero(mask)) << "not the whole disc";
  EXPECT_EQ(r.arm->driver().state().driver_state, robot::DriverState::idle);
  const cv::Mat sensed = r.arm->sense_canvas().bgr;
  cv::Mat grey;
  cv::cvtColor(sensed, grey, cv::COLOR_BGR2GRAY);
  EXPECT_LT(cv::mean(grey)[0], 254.5) << "the arm's canvas was not wiped";
  EXPECT_TRUE(r.watcher.pauses.empty());
}

TEST(ArmControl, ACancelWhilePausedStopsTheHeldArm) {
  PaintRun r;
  r.watcher.pause_at_stroke = 2;
  std::exception_ptr failure;
  std::thread job([&] {
    try {
      r.run();
    } catch (...) {
      failure = std::current_exception();
    }
  });
  ASSERT_TRUE(r.watcher.wait_for([&] { return !r.watcher.pauses.empty(); }));
  r.control.request_cancel();
  job.join();
  ASSERT_TRUE(failure);
  EXPECT_THROW(std::rethrow_exception(failure), JobCancelled);
  EXPECT_EQ(r.watcher.pauses, (std::vector<bool>{true, false}));
  EXPECT_EQ(r.dir.read_json("execution.json")["strokes_executed"], 2);
}

// paint.hold at_once: a pause asked for while a stroke is under way holds the arm in that stroke.
TEST(ArmControl, AtOnceAPauseHoldsTheArmMidStrokeUntilResumed) {
  PaintRun r("at_once");
  constexpr int kStroke = 3;
  int strokes_at_gate = -1;
  GatedDriver& gate = r.gate(kStroke, [&] {
    const std::lock_guard lock(r.watcher.mutex);
    strokes_at_gate = r.watcher.strokes;
    r.control.request_pause();
  });
  std::exception_ptr failure;
  std::thread job([&] {
    try {
      r.run();
    } catch (...) {
      failure = std::current_exception();
    }
  });
  ASSERT_TRUE(r.watcher.wait_for([&] { return !r.watcher.pauses.empty(); }))
      << "the observer never heard the pause";
  EXPECT_TRUE(r.watcher.pauses.front());
  EXPECT_EQ(strokes_at_gate, kStroke) << "the pause was asked for during stroke " << kStroke;
  const robot::ArmState held = r.arm->driver().state();
  EXPECT_EQ(held.driver_state, robot::DriverState::paused);
  EXPECT_EQ(held.stroke, kStroke) << "held in the stroke the pause was asked in";
  EXPECT_EQ(held.completed_segments, gate.gate_state.completed_segments);
  std::this_thread::sleep_for(300ms);
  {
    const std::lock_guard lock(r.watcher.mutex);
    EXPECT_EQ(r.watcher.strokes, kStroke) << "the stroke under way did not finish while held";
  }
  EXPECT_EQ(r.arm->driver().state().controller_time_s, held.controller_time_s)
      << "the simulated arm did not move while held";
  r.control.resume();
  job.join();
  ASSERT_FALSE(failure) << "the stage failed after the resume";
  EXPECT_EQ(r.watcher.pauses, (std::vector<bool>{true, false}));
  const nlohmann::json ex = r.dir.read_json("execution.json");
  EXPECT_EQ(ex["strokes_executed"], ex["strokes_planned"]) << "the held stroke was finished too";
  EXPECT_EQ(ex["strokes_planned"].get<int>(), r.planned_strokes());
  EXPECT_FALSE(ex.contains("cancelled"));
}

TEST(ArmControl, AtOnceACancelStopsTheArmMidStroke) {
  PaintRun r("at_once");
  constexpr int kStroke = 4;
  GatedDriver& gate = r.gate(kStroke, [&] { r.control.request_cancel(); });
  EXPECT_THROW(r.run(), JobCancelled);
  EXPECT_TRUE(gate.gate_passed);
  const nlohmann::json ex = r.dir.read_json("execution.json");
  EXPECT_TRUE(ex.value("cancelled", false));
  EXPECT_EQ(ex["strokes_executed"].get<int>(), kStroke)
      << "the stroke under way when the cancel came was not finished";
  EXPECT_EQ(r.arm->driver().state().driver_state, robot::DriverState::idle) << "stopped";
  EXPECT_TRUE(r.watcher.pauses.empty());
}

TEST(ArmControl, AtOnceACancelWhilePausedMidStrokeStopsTheHeldArm) {
  PaintRun r("at_once");
  (void)r.gate(2, [&] { r.control.request_pause(); });
  std::exception_ptr failure;
  std::thread job([&] {
    try {
      r.run();
    } catch (...) {
      failure = std::current_exception();
    }
  });
  ASSERT_TRUE(r.watcher.wait_for([&] { return !r.watcher.pauses.empty(); }));
  r.control.request_cancel();
  job.join();
  ASSERT_TRUE(failure);
  EXPECT_THROW(std::rethrow_exception(failure), JobCancelled);
  EXPECT_EQ(r.watcher.pauses, (std::vector<bool>{true, false}));
  EXPECT_EQ(r.dir.read_json("execution.json")["strokes_executed"], 2) << "stroke 2 not finished";
}

// The same on a GRBL machine (the fake, over TCP) in the bundled plotter studio: the canvas is at
// machine Z -70, so a brush below -69 mm is on it. The fake runs at 4x until the gate opens (the
// first status report of the stroke on the canvas), at a quarter of real time from there (the rest
// of the stroke then lasts far longer than the watcher's 10 ms), then fast again.
struct GrblPaintRun {
  robot::testing::FakeGrbl fake{[] {
    robot::testing::FakeGrblOptions o;
    o.time_scale = 4.0;
    o.settings = {{130, 600.0}, {131, 450.0}, {132, 80.0}};
    return o;
  }()};
  PaintRun r{"at_once"};

  GatedDriver* gate = nullptr;

  explicit GrblPaintRun(int stroke) {
    const std::string studio =
        (easel::testing::source_dir() / "assets/grbl/plotter-studio.json").string();
    r.arm = make_arm("grbl+tcp://127.0.0.1:" + std::to_string(fake.port()) + "?studio=" + studio +
                     "&canvas=none");
    gate = &r.gate(stroke, {});
    gate->brush_down = [this](const robot::ArmState& s) {
      if (s.tool_position_mm.z() >= -69.0) return false;
      fake.set_time_scale(0.25);  // the gate opens: slow while the hold is asked for
      return true;
    };
  }
  [[nodiscard]] bool fake_reaches(const std::string& state) const {
    for (int i = 0; i < 1000 && fake.state() != state; ++i)
      std::this_thread::sleep_for(10ms);
    return fake.state() == state;
  }
};

TEST(ArmControl, AtOnceAPauseHoldsAGrblMachineMidStrokeUntilResumed) {
  constexpr int kStroke = 3;
  int strokes_at_gate = -1;
  GrblPaintRun g(kStroke);
  g.gate->at_gate = [&] {
    const std::lock_guard lock(g.r.watcher.mutex);
    strokes_at_gate = g.r.watcher.strokes;
    g.r.control.request_pause();
  };
  std::exception_ptr failure;
  std::thread job([&] {
    try {
      g.r.run();
    } catch (...) {
      failure = std::current_exception();
    }
  });
  ASSERT_TRUE(g.r.watcher.wait_for([&] { return !g.r.watcher.pauses.empty(); }));
  EXPECT_EQ(strokes_at_gate, kStroke);
  // The fake's own word: held at rest, the brush still on the canvas, the stroke unfinished.
  ASSERT_TRUE(g.fake_reaches("Hold:0")) << g.fake.state();
  EXPECT_LT(g.fake.position_mm().z(), -69.0) << "held mid-stroke, on the canvas";
  {
    const std::lock_guard lock(g.r.watcher.mutex);
    EXPECT_EQ(g.r.watcher.strokes, kStroke) << "the stroke under way was not finished";
  }
  for (int i = 0; i < 100 && g.r.arm->driver().state().driver_state != robot::DriverState::paused;
       ++i)
    std::this_thread::sleep_for(10ms);  // the driver's next status report
  EXPECT_EQ(g.r.arm->driver().state().driver_state, robot::DriverState::paused);
  g.r.control.resume();
  ASSERT_TRUE(g.r.watcher.wait_for([&] { return g.r.watcher.pauses.size() == 2; }));
  g.fake.set_time_scale(40.0);
  job.join();
  ASSERT_FALSE(failure) << "the stage failed after the resume";
  const nlohmann::json ex = g.r.dir.read_json("execution.json");
  EXPECT_EQ(ex["strokes_executed"], ex["strokes_planned"]);
  EXPECT_EQ(ex["strokes_planned"].get<int>(), g.r.planned_strokes());
  EXPECT_EQ(g.fake.state(), "Idle");
  EXPECT_TRUE(g.fake.violations().empty());
}

TEST(ArmControl, AtOnceACancelStopsAGrblMachineMidStrokeConfirmed) {
  constexpr int kStroke = 3;
  GrblPaintRun g(kStroke);
  g.gate->at_gate = [&] { g.r.control.request_cancel(); };
  const auto asked = std::chrono::steady_clock::now();
  EXPECT_THROW(g.r.run(), JobCancelled);
  EXPECT_TRUE(g.gate->gate_passed);
  const nlohmann::json ex = g.r.dir.read_json("execution.json");
  EXPECT_TRUE(ex.value("cancelled", false));
  EXPECT_EQ(ex["strokes_executed"].get<int>(), kStroke) << "stroke " << kStroke << " unfinished";
  // Stopped and confirmed: held at rest, reset, Idle; no ALARM:3 (a reset in motion).
  EXPECT_EQ(g.fake.state(), "Idle");
  bool reset = false, alarm3 = false;
  for (const auto& e : g.fake.events()) {
    reset = reset || (e.what == "reset" && e.at >= asked);
    alarm3 = alarm3 || e.what == "alarm:3";
  }
  EXPECT_TRUE(reset);
  EXPECT_FALSE(alarm3);
  const std::size_t moves = g.fake.moves().size();
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(g.fake.moves().size(), moves) << "nothing was left queued";
  EXPECT_TRUE(g.fake.violations().empty());
}

TEST(ArmControl, TheHoldParameterIsCheckedInConfigure) {
  auto stage = take("paint");
  EXPECT_EQ(stage->configure(nullptr)["hold"], "between_strokes") << "the documented default";
  EXPECT_EQ(stage->configure({{"hold", "at_once"}})["hold"], "at_once");
  EXPECT_THROW((void)stage->configure({{"hold", "now"}}), ParamError);
  EXPECT_THROW((void)stage->configure({{"hold", true}}), ParamError);
}

TEST(ArmControl, TheObserverSeesTheArmAtMostTenTimesASecond) {
  PaintRun r;
  const auto start = std::chrono::steady_clock::now();
  r.run();
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto& arm = r.watcher.arm;
  ASSERT_GE(arm.size(), 2U);
  // By construction of the sampler, whatever the machine's speed: one per 100 ms at most.
  EXPECT_LE(static_cast<double>(arm.size()), elapsed_s * 10.0 + 2.0);
  const auto dof = static_cast<std::size_t>(r.arm->driver().capabilities().degrees_of_freedom);
  for (std::size_t i = 0; i < arm.size(); ++i) {
    EXPECT_EQ(arm[i].joints_rad.size(), dof) << i;
    EXPECT_EQ(arm[i].strokes_total, r.planned_strokes());
    EXPECT_GE(arm[i].force_n, 0.0);
    if (i > 0) {
      EXPECT_GE(arm[i].strokes_done, arm[i - 1].strokes_done) << i;
    }
  }
  EXPECT_TRUE(std::any_of(arm.begin(), arm.end(),
                          [](const ArmStateEvent& e) { return e.state == "executing"; }));
  // The last sample is the finished round.
  EXPECT_EQ(arm.back().strokes_done, r.planned_strokes());
  EXPECT_EQ(arm.back().state, "idle");
}

}  // namespace
}  // namespace easel::pipeline
