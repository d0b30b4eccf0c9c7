// `easel arm calibrate-canvas` and `easel arm status` against the fake UR controller on loopback,
// with the user's Enter presses scripted on stdin and the "jogging" done by moving the fake's tool
// between them.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "easel/robot/studio_config.hpp"
#include "easel/robot/testing/fake_ur_controller.hpp"
#include "easel/testing/test_support.hpp"

namespace {

using easel::robot::testing::FakeUrController;
using Clock = std::chrono::steady_clock;

/// The `easel` binary as a child with a pipe on stdin and one on stdout + stderr.
class Cli {
 public:
  explicit Cli(const std::vector<std::string>& args) {
    int in[2], out[2];
    if (::pipe(in) != 0 || ::pipe(out) != 0) throw std::runtime_error("pipe");
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(in[0], STDIN_FILENO);
      ::dup2(out[1], STDOUT_FILENO);
      ::dup2(out[1], STDERR_FILENO);
      ::close(in[0]);
      ::close(in[1]);
      ::close(out[0]);
      ::close(out[1]);
      std::vector<char*> argv;
      std::string exe = easel::testing::cli::cli_path();
      argv.push_back(exe.data());
      std::vector<std::string> copy = args;
      for (auto& a : copy)
        argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(exe.c_str(), argv.data());
      ::_exit(127);
    }
    ::close(in[0]);
    ::close(out[1]);
    stdin_ = in[1];
    stdout_ = out[0];
  }
  ~Cli() {
    if (stdin_ >= 0) ::close(stdin_);
    if (stdout_ >= 0) ::close(stdout_);
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  Cli(const Cli&) = delete;
  Cli& operator=(const Cli&) = delete;

  /// Reads output until it holds `text` (after what earlier waits consumed); false on timeout/EOF.
  bool wait_for(const std::string& text, std::chrono::seconds timeout = std::chrono::seconds(20)) {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
      if (const auto at = output_.find(text, consumed_); at != std::string::npos) {
        consumed_ = at + text.size();
        return true;
      }
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      if (left <= 0 || !read_some(static_cast<int>(left))) return false;
    }
  }
  void press_enter() {
    const char nl = '\n';
    ASSERT_EQ(::write(stdin_, &nl, 1), 1);
  }
  /// Closes stdin, reads to EOF and returns the exit code.
  int finish() {
    ::close(stdin_);
    stdin_ = -1;
    while (read_some(30000)) {
    }
    int status = 0;
    ::waitpid(pid_, &status, 0);
    reaped_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  [[nodiscard]] const std::string& output() const { return output_; }

 private:
  bool read_some(int timeout_ms) {
    pollfd p{stdout_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return false;
    char buf[4096];
    const ssize_t n = ::read(stdout_, buf, sizeof buf);
    if (n <= 0) return false;
    output_.append(buf, static_cast<std::size_t>(n));
    return true;
  }

  pid_t pid_ = -1;
  bool reaped_ = false;
  int stdin_ = -1, stdout_ = -1;
  std::string output_;
  std::size_t consumed_ = 0;
};

std::string uri_of(const FakeUrController& fake) {
  const auto p = fake.ports();
  return "ur://127.0.0.1:" + std::to_string(p.dashboard) + "," + std::to_string(p.secondary) + "," +
         std::to_string(p.rtde);
}

const Eigen::Vector3d kDown(3.14159265358979, 0.0, 0.0);  // tool z pointing down

/// Runs calibrate-canvas, touching `corners` (top-left, top-right, bottom-left) in turn.
int calibrate(FakeUrController& fake, const std::vector<Eigen::Vector3d>& corners,
              const std::vector<std::string>& extra, std::string& output) {
  std::vector<std::string> args = {"arm", "calibrate-canvas", "--arm", uri_of(fake)};
  args.insert(args.end(), extra.begin(), extra.end());
  Cli cli(args);
  const char* names[] = {"top-left", "top-right", "bottom-left"};
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const std::string prompt = std::string("onto the canvas's ") + names[i] + " corner";
    if (!cli.wait_for(prompt)) {
      ADD_FAILURE() << "no prompt for " << names[i] << ":\n" << cli.output();
      break;
    }
    fake.set_tool_pose(corners[i], kDown);  // the user jogs the tip there ...
    cli.press_enter();                      // ... and presses Enter
  }
  const int code = cli.finish();
  output = cli.output();
  return code;
}

TEST(CliArmCalibrate, WritesAStudioFileFromThreeTouchedCorners) {
  easel::testing::ScratchDir tmp;
  const auto studio = tmp / "studio.json";
  FakeUrController fake({20.0});
  std::string out;
  const int code =
      calibrate(fake, {{350.0, -150.0, 20.0}, {350.0, 150.0, 20.0}, {550.0, -150.0, 20.0}},
                {"--out", studio.string(), "--brush-tip-mm", "0,0,175"}, out);
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find("width 300.0 mm, height 200.0 mm, skew 0.00 deg"), std::string::npos) << out;
  EXPECT_NE(out.find("add paint_pots_mm"), std::string::npos) << out;
  const auto config = easel::robot::load_studio_file(studio);
  ASSERT_TRUE(config.corners);
  EXPECT_LT((config.corners->top_right_mm - Eigen::Vector3d(350, 150, 20)).norm(), 1e-6);
  EXPECT_LT((config.corners->bottom_left_mm - Eigen::Vector3d(550, -150, 20)).norm(), 1e-6);
  EXPECT_NEAR(config.layout.canvas_width_mm, 300.0, 1e-6);
  EXPECT_EQ(config.layout.brush.offset_mm, Eigen::Vector3d(0, 0, 175));
}

TEST(CliArmCalibrate, UpdatesOnlyTheCanvasOfAnExistingFile) {
  easel::testing::ScratchDir tmp;
  const auto studio = tmp / "studio.json";
  std::ofstream(studio) << R"({"version": 1,
    "canvas": {"corners_mm": {"top_left": [350, -150, 20], "top_right": [350, 150, 20],
                              "bottom_left": [550, -150, 20]}},
    "brush_tip_mm": [0, 0, 180], "paint_pots_mm": [[250, 250, 40]], "water_mm": [250, -250, 40]})";
  FakeUrController fake({20.0});
  std::string out;
  // The board moved 10 mm and is now 280 x 190 mm, slightly rotated.
  const int code =
      calibrate(fake, {{360.0, -140.0, 21.0}, {362.0, 140.0, 21.0}, {550.0, -141.5, 21.0}},
                {"--out", studio.string()}, out);
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find("Updated the canvas in"), std::string::npos) << out;
  const auto config = easel::robot::load_studio_file(studio);
  EXPECT_NEAR(config.layout.canvas_width_mm, 280.0, 0.01);
  EXPECT_EQ(config.layout.paint_pots_mm.size(), 1U);
  EXPECT_EQ(config.layout.brush.offset_mm, Eigen::Vector3d(0, 0, 180));
  ASSERT_TRUE(config.layout.water_mm);
}

TEST(CliArmCalibrate, RefusesBadCornersNamingTheFault) {
  easel::testing::ScratchDir tmp;
  const auto studio = tmp / "studio.json";
  FakeUrController fake({20.0});
  std::string out;
  // Enter pressed twice without moving: top-right is where top-left was.
  int code = calibrate(fake, {{350.0, -150.0, 20.0}, {350.0, -150.0, 20.0}, {550.0, -150.0, 20.0}},
                       {"--out", studio.string(), "--brush-tip-mm", "0,0,175"}, out);
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("top_right is only 0"), std::string::npos) << out;
  EXPECT_NE(out.find("nothing was written"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(studio));

  // A bottom-left 20 degrees off square.
  code = calibrate(fake, {{350.0, -150.0, 20.0}, {350.0, 150.0, 20.0}, {550.0, -77.2, 20.0}},
                   {"--out", studio.string(), "--brush-tip-mm", "0,0,175"}, out);
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("away from square"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(studio));

  // stdin closed before the last corner.
  code = calibrate(fake, {{350.0, -150.0, 20.0}, {350.0, 150.0, 20.0}},
                   {"--out", studio.string(), "--brush-tip-mm", "0,0,175"}, out);
  EXPECT_NE(code, 0) << out;
  EXPECT_NE(out.find("stdin closed before the bottom-left corner"), std::string::npos) << out;

  // A new file without the brush tip: refused before the arm is touched.
  code = calibrate(fake, {}, {"--out", studio.string()}, out);
  EXPECT_EQ(code, 2) << out;
  EXPECT_NE(out.find("--brush-tip-mm"), std::string::npos) << out;
}

TEST(CliArmStatus, ShowsToolPoseAndSafety) {
  FakeUrController fake({20.0});
  fake.set_tool_pose({412.5, -37.25, 88.0}, kDown);
  const auto o = easel::testing::cli::run_cli("arm status --arm " + uri_of(fake));
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("driver: idle"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("safety: normal"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("tool position (mm, base frame): 412.50 -37.25 88.00"), std::string::npos)
      << o.output;
  const auto j = easel::testing::cli::run_cli("arm status --json --arm " + uri_of(fake));
  ASSERT_EQ(j.exit_code, 0) << j.output;
  const auto parsed = nlohmann::json::parse(j.output);
  EXPECT_EQ(parsed["safety"], "normal");
  EXPECT_NEAR(parsed["tool_position_mm"][1].get<double>(), -37.25, 1e-6);
  EXPECT_EQ(parsed["joints_rad"].size(), 6U);

  const auto down = easel::testing::cli::run_cli("arm status --arm ur://127.0.0.1:1,2,3");
  EXPECT_EQ(down.exit_code, 1) << down.output;
  EXPECT_NE(down.output.find("dashboard"), std::string::npos) << down.output;
}

}  // namespace
