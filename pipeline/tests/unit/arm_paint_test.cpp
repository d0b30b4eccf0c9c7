// Painting with an arm: make_arm, the paint stage on the simulated studio and on an arm that
// cannot sense, and the arm as part of a job's identity.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "easel/perception/colour_space.hpp"
#include "easel/pipeline/arm.hpp"
#include "easel/pipeline/errors.hpp"
#include "easel/pipeline/job.hpp"
#include "easel/planning/palette.hpp"
#include "easel/testing/disc_target.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::pipeline {
namespace {

std::unique_ptr<Stage> take(const std::string& name) {
  auto list = default_stages();
  for (auto& s : list) {
    if (s->name() == name) return std::move(s);
  }
  return nullptr;
}

std::string sim_spec() {
  return "sim:" + (easel::testing::source_dir() / "assets/studio/scene.json").string();
}

// A two-colour disc, as the segment and colour stages would leave it.
void write_target(JobDirectory& dir) {
  const auto target = easel::testing::disc_target();
  dir.write_image("mask.png", target.mask);
  dir.write_image("labels.png", target.labels);
  dir.write_json("palette.json", target.palette);
}

struct Recorder final : Observer {
  void on_progress(const std::string&, double fraction, const std::string&) override {
    progress.push_back(fraction);
  }
  void on_snapshot(const std::string&, const cv::Mat& bgr) override {
    ++snapshots;
    last_snapshot = bgr.clone();
  }
  void on_log(LogLevel level, const std::string& message) override {
    if (level == LogLevel::warning) warnings.push_back(message);
  }
  std::vector<double> progress;
  int snapshots = 0;
  cv::Mat last_snapshot;
  std::vector<std::string> warnings;
};

nlohmann::json run_stage(const std::string& name, JobDirectory& dir, const nlohmann::json& params,
                         Arm* arm, Recorder& observer) {
  auto stage = take(name);
  (void)stage->configure(params);
  StageContext ctx(dir, observer, name);
  ctx.set_arm(arm);
  stage->run(ctx);
  return ctx.metrics_value();
}

double mean_delta_e_inside(const cv::Mat& bgr, const cv::Mat& mask, const cv::Mat& labels,
                           const planning::Palette& palette) {
  const cv::Mat lab = perception::bgr_to_lab(bgr);
  const cv::Mat target =
      planning::target_lab(labels, mask, palette, perception::Lab{100.F, 0.F, 0.F});
  double sum = 0.0;
  int n = 0;
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      if (mask.at<unsigned char>(y, x) == 0) continue;
      sum += cv::norm(lab.at<cv::Vec3f>(y, x) - target.at<cv::Vec3f>(y, x));
      ++n;
    }
  }
  return sum / n;
}

TEST(MakeArm, ParsesTheSpecAndNamesWhatIsWrong) {
  EXPECT_EQ(make_arm("model"), nullptr);
  for (const std::string bad :
       {"robot", "sim:", "sim:/no/such/scene.json", "ur://", "Sim", "ur://127.0.0.1:1,2,3",
        "ur://127.0.0.1?studio=/no/such.json", "sim?canvas=none", "sim?canvas=bogus",
        "sim?canvas=posted&canvas=posted"}) {
    try {
      (void)make_arm(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("'" + bad + "'"), std::string::npos) << e.what();
    }
  }
  const auto arm = make_arm(sim_spec());
  ASSERT_NE(arm, nullptr);
  EXPECT_EQ(arm->spec(), sim_spec());
  EXPECT_EQ(arm->driver_name(), "sim");
  EXPECT_TRUE(arm->can_sense());
  EXPECT_EQ(arm->driver().state().driver_state, robot::DriverState::idle);
  EXPECT_GT(arm->driver().capabilities().min_footprint_radius_mm, 0.0);
  const CanvasView view = arm->sense_canvas();
  EXPECT_EQ(view.bgr.cols, static_cast<int>(std::lround(400.0 * view.px_per_mm)));
  EXPECT_EQ(arm->canvas_source(), CanvasSource::rendered);
  EXPECT_EQ(arm->canvas_inbox(), nullptr);

  const auto posted = make_arm("sim?canvas=posted");
  ASSERT_NE(posted, nullptr);
  EXPECT_EQ(posted->spec(), "sim?canvas=posted");
  EXPECT_EQ(posted->canvas_source(), CanvasSource::posted);
  EXPECT_TRUE(posted->can_sense());
  ASSERT_NE(posted->canvas_inbox(), nullptr);
  EXPECT_THROW((void)posted->sense_canvas(), std::logic_error);
  EXPECT_EQ(posted->canvas_photo_options().layout.canvas_width_mm, 400.0);
  EXPECT_DOUBLE_EQ(posted->canvas_photo_options().px_per_mm, view.px_per_mm);
  ASSERT_TRUE(posted->simulated_canvas().has_value());
}

TEST(ArmPaint, SimulatedStudioPaintsThePlanAndTheFeedbackRounds) {
  easel::testing::ScratchDir scratch;
  JobDirectory dir(scratch.path());
  write_target(dir);
  Recorder quiet;
  (void)run_stage("orientation", dir, nullptr, nullptr, quiet);
  (void)run_stage(
      "plan", dir,
      {{"canvas_width_mm", 160.0}, {"canvas_height_mm", 120.0}, {"radii_mm", {5.0, 2.5}}}, nullptr,
      quiet);
  const auto arm = make_arm(sim_spec());
  Recorder observer;
  const nlohmann::json metrics =
      run_stage("paint", dir, {{"rounds", 1}, {"snapshot_every_strokes", 5}}, arm.get(), observer);

  const nlohmann::json ex = dir.read_json("execution.json");
  EXPECT_EQ(ex["driver"], sim_spec());
  EXPECT_TRUE(ex["sensed"].get<bool>());
  ASSERT_GE(ex["rounds"].size(), 1U);
  int planned = 0, executed = 0;
  for (const auto& r : ex["rounds"]) {
    planned += r["strokes_planned"].get<int>();
    executed += r["strokes_executed"].get<int>();
    EXPECT_GT(r["sim_time_s"].get<double>(), 0.0);
  }
  EXPECT_EQ(ex["strokes_planned"].get<int>(), planned);
  EXPECT_EQ(ex["strokes_executed"].get<int>(), executed);
  EXPECT_EQ(executed, planned) << "every stroke keeps the brush on the canvas";
  EXPECT_GT(planned, 10);
  EXPECT_EQ(ex["rounds"][0]["strokes_planned"].get<int>(),
            dir.read_json("strokes.json")["strokes"].size());
  EXPECT_EQ(metrics["strokes_planned"], planned);
  EXPECT_EQ(metrics["strokes_executed"], executed);
  EXPECT_GT(ex["real_time_factor"].get<double>(), 1.0);

  // Feedback strokes are never finer than the brush's smallest footprint.
  const double floor = arm->driver().capabilities().min_footprint_radius_mm;
  const nlohmann::json fb = dir.read_json("feedback.json");
  EXPECT_DOUBLE_EQ(fb["min_feedback_radius_mm"].get<double>(), floor);
  for (const auto& r : fb["feedback_radii_mm"])
    EXPECT_GE(r.get<double>(), floor);
  const nlohmann::json added = dir.read_json("feedback_strokes.json");
  for (const auto& s : added["strokes"])
    EXPECT_GE(s["radius_mm"].get<double>(), floor - 1e-9);

  // The painting resembles the target: far closer than the bare canvas.
  const cv::Mat mask = dir.read_image("mask.png");
  const cv::Mat labels = dir.read_image("labels.png");
  const planning::Palette palette = planning::palette_from_json(dir.read_json("palette.json"));
  const cv::Mat canvas = dir.read_image("canvas.png");
  ASSERT_EQ(canvas.size(), mask.size());
  const cv::Mat blank(mask.size(), CV_8UC3, cv::Scalar(255, 255, 255));
  const double painted = mean_delta_e_inside(canvas, mask, labels, palette);
  const double bare = mean_delta_e_inside(blank, mask, labels, palette);
  EXPECT_LT(painted, 0.5 * bare) << "painted " << painted << " vs bare " << bare;
  EXPECT_TRUE(dir.has("canvas_round_0.png"));

  // A watcher saw the canvas change while the arm painted, and progress only went forward.
  EXPECT_GE(observer.snapshots, planned / 5);
  ASSERT_FALSE(observer.progress.empty());
  for (std::size_t i = 1; i < observer.progress.size(); ++i)
    EXPECT_GE(observer.progress[i], observer.progress[i - 1]);
  EXPECT_TRUE(observer.warnings.empty());
}

TEST(ArmPaint, ACanvasLargerThanTheStudiosIsRefusedNamingBoth) {
  easel::testing::ScratchDir scratch;
  JobDirectory dir(scratch.path());
  write_target(dir);
  Recorder quiet;
  (void)run_stage("orientation", dir, nullptr, nullptr, quiet);
  (void)run_stage("plan", dir, {{"canvas_width_mm", 600.0}, {"canvas_height_mm", 450.0}}, nullptr,
                  quiet);
  const auto arm = make_arm(sim_spec());
  try {
    (void)run_stage("paint", dir, {{"rounds", 0}}, arm.get(), quiet);
    FAIL() << "expected a refusal";
  } catch (const std::exception& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("invalid_goal"), std::string::npos) << what;
    EXPECT_NE(what.find("larger than the scene"), std::string::npos) << what;
  }
}

// An arm without a camera: it acknowledges every stroke; nothing can be sensed.
class BlindDriver final : public robot::ArmDriver {
 public:
  robot::Status connect() override { return {}; }
  void disconnect() override {}
  [[nodiscard]] robot::Capabilities capabilities() const override { return {}; }
  robot::ExecutionResult execute(const planning::Trajectory& t,
                                 const robot::ExecuteCallbacks& cb) override {
    robot::ExecutionResult r;
    for (const auto& m : t.motions) {
      if (m.kind != planning::MotionKind::paint) continue;
      if (unconfirmed && r.strokes_done.size() == 2) {
        // A driver that lost its controller and could not confirm the stop.
        r.status = {robot::ErrorCode::connection_failed,
                    "the arm may still be moving: check the pendant (no answer)"};
        r.motion_unconfirmed = true;
        break;
      }
      r.strokes_done.push_back(m.stroke);
      if (cb.on_stroke_done) {
        cb.on_stroke_done({m.stroke, static_cast<int>(r.strokes_done.size()), t.stroke_count()});
      }
    }
    ++executions;
    return r;
  }
  robot::Status pause() override { return {}; }
  robot::Status resume() override { return {}; }
  robot::Status stop() override { return {}; }
  [[nodiscard]] robot::ArmState state() const override { return {}; }
  int executions = 0;
  bool unconfirmed = false;
};

class BlindArm final : public Arm {
 public:
  [[nodiscard]] std::string spec() const override { return "blind://test"; }
  [[nodiscard]] std::string driver_name() const override { return "blind"; }
  [[nodiscard]] robot::ArmDriver& driver() override { return driver_; }
  [[nodiscard]] CanvasSource canvas_source() const override { return CanvasSource::none; }
  [[nodiscard]] CanvasView sense_canvas() override { throw std::logic_error("blind"); }
  BlindDriver driver_;
};

TEST(ArmPaint, AnArmThatCannotSensePaintsTheOpenLoopPlanOnly) {
  easel::testing::ScratchDir scratch;
  JobDirectory dir(scratch.path());
  write_target(dir);
  Recorder quiet;
  (void)run_stage("orientation", dir, nullptr, nullptr, quiet);
  (void)run_stage("plan", dir, {{"canvas_width_mm", 160.0}, {"canvas_height_mm", 120.0}}, nullptr,
                  quiet);
  BlindArm arm;
  Recorder observer;
  const auto metrics = run_stage("paint", dir, {{"rounds", 3}}, &arm, observer);
  EXPECT_EQ(arm.driver_.executions, 1);
  ASSERT_EQ(observer.warnings.size(), 1U);
  EXPECT_NE(observer.warnings[0].find("cannot sense"), std::string::npos);
  const auto ex = dir.read_json("execution.json");
  EXPECT_FALSE(ex["sensed"].get<bool>());
  EXPECT_EQ(ex["rounds"].size(), 1U);
  EXPECT_EQ(metrics["strokes_executed"], metrics["strokes_planned"]);
  // canvas.png is the 2D model's prediction of the plan, not a blank canvas.
  const cv::Mat canvas = dir.read_image("canvas.png");
  cv::Mat grey;
  cv::cvtColor(canvas, grey, cv::COLOR_BGR2GRAY);
  EXPECT_LT(cv::mean(grey)[0], 250.0);
}

TEST(ArmPaint, AStopTheArmDidNotConfirmIsAnAlarmNotAFailureLikeTheOthers) {
  easel::testing::ScratchDir scratch;
  JobDirectory dir(scratch.path());
  write_target(dir);
  Recorder quiet;
  (void)run_stage("orientation", dir, nullptr, nullptr, quiet);
  (void)run_stage("plan", dir, {{"canvas_width_mm", 160.0}, {"canvas_height_mm", 120.0}}, nullptr,
                  quiet);
  BlindArm arm;
  arm.driver_.unconfirmed = true;
  try {
    (void)run_stage("paint", dir, {{"rounds", 0}}, &arm, quiet);
    FAIL() << "expected an ArmAlarm";
  } catch (const ArmAlarm& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("the arm may still be moving: check the pendant"), std::string::npos)
        << what;
    EXPECT_NE(what.find("(2 of "), std::string::npos) << what;  // what is on the canvas
  }
}

TEST(ArmPaint, TheArmIsPartOfWhatMakesAJobTheSameJob) {
  easel::testing::ScratchDir scratch;
  const cv::Mat image(40, 60, CV_8UC3, cv::Scalar(90, 120, 150));
  cv::imwrite((scratch.path() / "l.png").string(), image);
  cv::imwrite((scratch.path() / "r.png").string(), image);
  JobInputs in;
  in.left = scratch.path() / "l.png";
  in.right = scratch.path() / "r.png";
  StageList none;
  Recorder quiet;
  RunOptions with_arm;
  with_arm.arm = std::make_shared<BlindArm>();
  const auto out = scratch.path() / "job";
  ASSERT_TRUE(run_job(in, none, out, quiet, with_arm).succeeded());
  EXPECT_EQ(JobDirectory(out).read_json("manifest.json")["arm"], "blind://test");
  EXPECT_TRUE(run_job(in, none, out, quiet, with_arm).succeeded()) << "same arm: resumed";
  EXPECT_THROW((void)run_job(in, none, out, quiet, RunOptions{}), InputError)
      << "the model is another job";
}

}  // namespace
}  // namespace easel::pipeline
