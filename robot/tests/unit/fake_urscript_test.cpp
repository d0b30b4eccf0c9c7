// The fake UR controller's URScript interpreter: it compiles and runs the driver's resident control
// program (robot/resources/easel_control.script) against a TCP listener standing in for the PC.

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "easel/robot/testing/fake_ur_controller.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::robot {
namespace {

using namespace std::chrono_literals;
using testing::FakeUrController;
using Clock = std::chrono::steady_clock;

constexpr int kConsumedRegister = 25;
constexpr int kProgressRegister = 26;
constexpr std::int32_t kStartProgress = 100;

sockaddr_in loopback(std::uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(port);
  return a;
}

// The PC's end of the motion link: a listener on 127.0.0.1 that sends big-endian int32s.
class TestListener {
 public:
  TestListener() {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a = loopback(0);
    if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        ::listen(fd_, 4) != 0)
      throw std::runtime_error("listener setup failed");
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
  }
  ~TestListener() {
    close_client();
    ::close(fd_);
  }
  TestListener(const TestListener&) = delete;
  TestListener& operator=(const TestListener&) = delete;

  [[nodiscard]] std::uint16_t port() const { return port_; }
  bool accept(std::chrono::milliseconds timeout) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) != 1) return false;
    client_ = ::accept(fd_, nullptr, nullptr);
    return client_ >= 0;
  }
  void send(const std::vector<std::int32_t>& ints) {
    std::vector<std::uint8_t> bytes;
    for (const auto v : ints) {
      const auto u = static_cast<std::uint32_t>(v);
      for (int shift = 24; shift >= 0; shift -= 8)
        bytes.push_back(static_cast<std::uint8_t>(u >> shift));
    }
    ASSERT_EQ(::send(client_, bytes.data(), bytes.size(), MSG_NOSIGNAL),
              static_cast<ssize_t>(bytes.size()));
  }
  void close_client() {
    if (client_ >= 0) ::close(client_);
    client_ = -1;
  }
  /// The fake closed its end within `timeout`.
  bool peer_closed(std::chrono::milliseconds timeout) {
    pollfd p{client_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) != 1) return false;
    char c = 0;
    return ::recv(client_, &c, 1, 0) <= 0;
  }

 private:
  int fd_ = -1;
  int client_ = -1;
  std::uint16_t port_ = 0;
};

// What the driver does: the program to the secondary interface.
void send_program(std::uint16_t port, const std::string& script) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a = loopback(port);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::send(fd, script.data(), script.size(), MSG_NOSIGNAL),
            static_cast<ssize_t>(script.size()));
  ::close(fd);
}

// One Dashboard command on a fresh session: its reply.
std::string dashboard(std::uint16_t port, const std::string& command) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a = loopback(port);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return "(no connection)";
  const auto read_line = [fd] {
    std::string line;
    char c = 0;
    while (::recv(fd, &c, 1, 0) == 1 && c != '\n')
      line += c;
    return line;
  };
  (void)read_line();  // the banner
  const std::string text = command + "\n";
  (void)::send(fd, text.data(), text.size(), MSG_NOSIGNAL);
  std::string reply = read_line();
  ::close(fd);
  return reply;
}

bool wait_until(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  while (!done()) {
    if (Clock::now() > end) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

// Runs a program that needs no link and waits for it to end.
void run_to_end(FakeUrController& fake, const std::string& script) {
  send_program(fake.ports().secondary, script);
  ASSERT_TRUE(
      wait_until([&] { return fake.programs().size() == 1 && !fake.program_running(); }, 2s));
}

void replace_all(std::string& s, const std::string& from, const std::string& to) {
  for (auto at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
}

struct ControlParams {
  std::uint16_t port = 0;
  std::string read_timeout_s = "1.0";
};

// robot/resources/easel_control.script with literals, as the driver instantiates it. The watchdog
// wants a keep-alive at 0.2 Hz: no RTDE client runs here, and every test ends well within 5 s.
std::string control_program(const ControlParams& p) {
  std::ifstream in(easel::testing::source_dir() / "robot/resources/easel_control.script");
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  EXPECT_FALSE(s.empty()) << "robot/resources/easel_control.script not found";
  replace_all(s, "{{TCP}}", "0, 0, 0.1, 0, 0, 0");
  replace_all(s, "{{KEEPALIVE_REGISTER}}", "24");
  replace_all(s, "{{WATCHDOG_HZ}}", "0.2");
  replace_all(s, "{{CONSUMED_REGISTER}}", std::to_string(kConsumedRegister));
  replace_all(s, "{{PROGRESS_REGISTER}}", std::to_string(kProgressRegister));
  replace_all(s, "{{START_PROGRESS}}", std::to_string(kStartProgress));
  replace_all(s, "{{HOST}}", "127.0.0.1");
  replace_all(s, "{{PORT}}", std::to_string(p.port));
  replace_all(s, "{{READ_TIMEOUT_S}}", p.read_timeout_s);
  EXPECT_EQ(s.find("{{"), std::string::npos) << "a placeholder the test does not know";
  return s;
}

// [kind, x, y, z, rx, ry, rz, speed, acceleration, blend, dwell, progress], scaled by 1e6 but
// kind and progress.
std::vector<std::int32_t> message(int kind, const std::array<double, 6>& pose, double speed,
                                  double blend, double dwell, std::int32_t progress) {
  const auto scaled = [](double v) { return static_cast<std::int32_t>(std::lround(v * 1e6)); };
  std::vector<std::int32_t> m{kind};
  for (const double v : pose)
    m.push_back(scaled(v));
  for (const double v : {speed, 1.2, blend, dwell})
    m.push_back(scaled(v));
  m.push_back(progress);
  return m;
}

std::vector<std::int32_t> writes_to(const FakeUrController& fake, int address) {
  std::vector<std::int32_t> out;
  for (const auto& w : fake.register_writes()) {
    if (w.address == address) out.push_back(w.value);
  }
  return out;
}

double write_time(const FakeUrController& fake, int address, std::int32_t value) {
  for (const auto& w : fake.register_writes()) {
    if (w.address == address && w.value == value) return w.time_s;
  }
  return -1.0;
}

double move_end_time(const FakeUrController& fake, int move) {
  double t = -1.0;
  for (const auto& s : fake.path()) {
    if (s.move == move) t = s.time_s;
  }
  return t;
}

std::string compile_error(const std::string& script) {
  try {
    (void)testing::compile_urscript(script);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(compiled)";
}

const char* const kLinkLost = "easel: the motion link closed or fell silent; stopped";

TEST(FakeUrScript, CompilesTheControlProgram) {
  const std::string script = control_program({.port = 50002});
  const auto compiled = testing::compile_urscript(script);
  EXPECT_EQ(compiled.name, "easel_control");
  EXPECT_EQ(compiled.line_count, static_cast<int>(std::count(script.begin(), script.end(), '\n')));
  for (const char* fn :
       {"socket_open", "socket_read_binary_integer", "movel", "movej", "rtde_set_watchdog",
        "pose_trans", "get_actual_tcp_pose", "socket_close"}) {
    EXPECT_NE(std::find(compiled.calls.begin(), compiled.calls.end(), fn), compiled.calls.end())
        << fn;
  }
  ASSERT_GE(compiled.calls.size(), 2u);
  EXPECT_EQ(compiled.calls[0], "set_tcp");
  EXPECT_EQ(compiled.calls[1], "rtde_set_watchdog");
}

TEST(FakeUrScript, RunsTheControlProgramToTheEndMessage) {
  FakeUrController fake;
  TestListener pc;
  send_program(fake.ports().secondary, control_program({.port = pc.port()}));
  ASSERT_TRUE(pc.accept(2s)) << fake.last_script_error();
  constexpr double pi = std::numbers::pi;
  pc.send(message(1, {0.35, 0.0, 0.3, pi, 0, 0}, 0.1, 0.001, 0.0, 101));
  pc.send(message(2, {0.35, 0.05, 0.3, pi, 0, 0}, 0.5, 0.0, 0.4, 102));
  pc.send(message(3, {0, 0, -0.01, 0, 0, 0}, 0.05, 0.0, 0.0, 103));  // lift 10 mm, tool frame
  pc.send(message(0, {}, 0, 0, 0, 0));
  ASSERT_TRUE(wait_until([&] { return !fake.program_running(); }, 2s));
  EXPECT_TRUE(pc.peer_closed(1s)) << "the program's socket_close";
  EXPECT_EQ(fake.last_script_error(), "");
  EXPECT_TRUE(fake.messages().empty());

  const auto moves = fake.moves();
  ASSERT_EQ(moves.size(), 3u);
  EXPECT_TRUE(moves[0].linear);
  EXPECT_LT((moves[0].target_mm - Eigen::Vector3d(350, 0, 300)).norm(), 1e-6);
  EXPECT_NEAR(moves[0].speed_mm_s, 100.0, 1e-9);
  EXPECT_NEAR(moves[0].blend_mm, 1.0, 1e-9);
  EXPECT_FALSE(moves[1].linear);
  EXPECT_LT((moves[1].target_mm - Eigen::Vector3d(350, 50, 300)).norm(), 1e-6);
  EXPECT_NEAR(moves[1].speed_mm_s, 0.5 * 300.0, 1e-9);  // joint_move_mm_per_rad × rad/s
  EXPECT_TRUE(moves[2].linear);
  EXPECT_LT((moves[2].target_mm - Eigen::Vector3d(350, 50, 310)).norm(), 1e-3)
      << "the tool points down: the tool frame's -z is up";
  EXPECT_NEAR(moves[2].speed_mm_s, 50.0, 1e-9);
  for (const auto& m : moves)
    EXPECT_TRUE(m.completed);

  EXPECT_EQ(writes_to(fake, kConsumedRegister), (std::vector<std::int32_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(writes_to(fake, kProgressRegister),
            (std::vector<std::int32_t>{kStartProgress, 101, 102, 103}));
  // Progress is written once the move is done; the movej's dwell takes 0.4 s simulated first.
  EXPECT_NEAR(write_time(fake, kProgressRegister, 101) - move_end_time(fake, moves[0].index), 0.0,
              0.005);
  EXPECT_NEAR(write_time(fake, kProgressRegister, 102) - move_end_time(fake, moves[1].index), 0.4,
              0.005);
}

TEST(FakeUrScript, ALinkClosedMidJobStopsTheProgram) {
  FakeUrController fake;
  TestListener pc;
  send_program(fake.ports().secondary, control_program({.port = pc.port()}));
  ASSERT_TRUE(pc.accept(2s)) << fake.last_script_error();
  pc.send(message(1, {0.3, 0.05, 0.3, std::numbers::pi, 0, 0}, 0.1, 0.0, 0.0, 101));
  pc.close_client();  // what was sent before the close is still read
  ASSERT_TRUE(wait_until([&] { return !fake.program_running(); }, 2s));
  EXPECT_EQ(fake.messages(), std::vector<std::string>{kLinkLost});
  EXPECT_EQ(fake.last_script_error(), "");
  ASSERT_EQ(fake.moves().size(), 1u);
  EXPECT_TRUE(fake.moves()[0].completed);
  EXPECT_EQ(writes_to(fake, kConsumedRegister), (std::vector<std::int32_t>{0, 1}));
  EXPECT_EQ(writes_to(fake, kProgressRegister), (std::vector<std::int32_t>{kStartProgress, 101}));
}

TEST(FakeUrScript, DroppedLinksCloseTheProgramsSocketAfterItsMove) {
  FakeUrController fake;
  TestListener pc;
  send_program(fake.ports().secondary, control_program({.port = pc.port()}));
  ASSERT_TRUE(pc.accept(2s)) << fake.last_script_error();
  // 400 mm at 100 mm/s: 4 s simulated, 0.2 s real.
  pc.send(message(1, {0.3, 0.4, 0.3, std::numbers::pi, 0, 0}, 0.1, 0.0, 0.0, 101));
  ASSERT_TRUE(wait_until([&] { return fake.moves().size() == 1; }, 1s));
  fake.drop_links(50ms);
  ASSERT_TRUE(wait_until([&] { return !fake.program_running(); }, 2s));
  EXPECT_EQ(fake.fault_count(), 1);
  ASSERT_EQ(fake.moves().size(), 1u);
  EXPECT_TRUE(fake.moves()[0].completed) << "the program keeps running its move";
  EXPECT_EQ(fake.messages(), std::vector<std::string>{kLinkLost});
  EXPECT_EQ(writes_to(fake, kProgressRegister), (std::vector<std::int32_t>{kStartProgress, 101}));
}

TEST(FakeUrScript, ASilentLinkTimesOutInRealTime) {
  FakeUrController fake;
  TestListener pc;
  send_program(fake.ports().secondary,
               control_program({.port = pc.port(), .read_timeout_s = "0.3"}));
  ASSERT_TRUE(pc.accept(2s)) << fake.last_script_error();
  const auto t0 = Clock::now();
  ASSERT_TRUE(wait_until([&] { return !fake.program_running(); }, 2s));
  const double waited = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_GE(waited, 0.29);
  EXPECT_LT(waited, 1.0);
  EXPECT_EQ(fake.messages(), std::vector<std::string>{kLinkLost});
  EXPECT_TRUE(fake.moves().empty());
  EXPECT_EQ(writes_to(fake, kConsumedRegister), std::vector<std::int32_t>{0});
}

TEST(FakeUrScript, AReadsTimeoutStandsStillWhileTheProgramIsPaused) {
  FakeUrController fake;
  TestListener pc;
  send_program(fake.ports().secondary,
               control_program({.port = pc.port(), .read_timeout_s = "0.3"}));
  ASSERT_TRUE(pc.accept(2s)) << fake.last_script_error();
  EXPECT_EQ(dashboard(fake.ports().dashboard, "pause"), "Pausing program");
  std::this_thread::sleep_for(400ms);
  EXPECT_TRUE(fake.program_running()) << "paused longer than the read timeout";
  EXPECT_EQ(dashboard(fake.ports().dashboard, "play"), "Starting program");
  pc.send(message(1, {0.3, 0.05, 0.3, std::numbers::pi, 0, 0}, 0.25, 0.0, 0.0, 101));
  pc.send(message(0, {}, 0, 0, 0, 0));
  ASSERT_TRUE(wait_until([&] { return !fake.program_running(); }, 2s));
  EXPECT_TRUE(fake.messages().empty());
  EXPECT_EQ(writes_to(fake, kConsumedRegister), (std::vector<std::int32_t>{0, 1, 2}));
}

TEST(FakeUrScript, NoListenerMeansNoMotion) {
  std::uint16_t port = 0;
  {
    TestListener gone;  // a port nobody listens on once it closes
    port = gone.port();
  }
  FakeUrController fake;
  run_to_end(fake, control_program({.port = port}));
  EXPECT_EQ(fake.messages(), std::vector<std::string>{"easel: the motion link did not open"});
  EXPECT_TRUE(fake.moves().empty());
  EXPECT_EQ(fake.last_script_error(), "");
}

TEST(FakeUrScript, CompileErrorsNameTheLine) {
  EXPECT_EQ(compile_error("def f():\n  popup(\"hi\")\nend\n"),
            "URScript line 2 'popup(\"hi\")': unknown function 'popup'");
  const std::string open_if = compile_error("def f():\n  if True:\n    sync()\n");
  EXPECT_NE(open_if.find("line 2 'if True:'"), std::string::npos) << open_if;
  EXPECT_NE(open_if.find("missing 'end'"), std::string::npos) << open_if;
  const std::string open_def = compile_error("def f():\n  sync()\n");
  EXPECT_NE(open_def.find("line 1 'def f():'"), std::string::npos) << open_def;
  EXPECT_NE(open_def.find("missing 'end'"), std::string::npos) << open_def;
  const std::string pose = compile_error("def f():\n  movel(p[0, 0, 0, 0, 0], v=0.1)\nend\n");
  EXPECT_NE(pose.find("line 2"), std::string::npos) << pose;
  EXPECT_NE(pose.find("6 elements, not 5"), std::string::npos) << pose;
  const std::string colon = compile_error("def f():\n  while True\n    sync()\n  end\nend\n");
  EXPECT_NE(colon.find("line 2 'while True': expected ':'"), std::string::npos) << colon;
  const std::string keyword =
      compile_error("def f():\n  movel(p[0, 0, 0, 0, 0, 0], speed=1)\nend\n");
  EXPECT_NE(keyword.find("no parameter 'speed'"), std::string::npos) << keyword;
  const std::string unknown = compile_error("def f():\n  x = y + 1\nend\n");
  EXPECT_NE(unknown.find("line 2 'x = y + 1': variable 'y' is never assigned"), std::string::npos)
      << unknown;
  const std::string after = compile_error("def f():\nend\nsync()\n");
  EXPECT_NE(after.find("line 3"), std::string::npos) << after;
  const std::string missing = compile_error("def f():\n  stopj()\nend\n");
  EXPECT_NE(missing.find("needs argument 'a'"), std::string::npos) << missing;
  EXPECT_NE(compile_error("  movel(p[0,0,0,0,0,0])\n").find("must start with 'def"),
            std::string::npos);
  EXPECT_EQ(compile_error("def f():\n  x = 1 # a trailing comment\n  # a comment\nend\n"),
            "(compiled)");
}

TEST(FakeUrScript, ABusyLoopIsAborted) {
  FakeUrController fake;
  run_to_end(fake, "def spin():\n  x = 0\n  while True:\n    x = x + 1\n  end\nend\n");
  EXPECT_NE(fake.last_script_error().find("runtime too much behind"), std::string::npos)
      << fake.last_script_error();
}

TEST(FakeUrScript, RuntimeErrorsStopTheProgram) {
  FakeUrController fake;
  run_to_end(fake, "def f():\n  m = [1, 2]\n  x = m[2]\n  textmsg(\"not reached\")\nend\n");
  EXPECT_NE(fake.last_script_error().find("URScript line 3 'x = m[2]': index 2 out of range"),
            std::string::npos)
      << fake.last_script_error();
  EXPECT_TRUE(fake.messages().empty());
  FakeUrController other;
  run_to_end(other, "def f():\n  if 1:\n    sync()\n  end\nend\n");
  EXPECT_NE(other.last_script_error().find("a condition must be a boolean"), std::string::npos)
      << other.last_script_error();
}

TEST(FakeUrScript, SyncTakesAStepAndPoseTransComposes) {
  FakeUrController fake;
  const double quarter = std::numbers::pi / 4;
  const std::string q = std::to_string(quarter);
  run_to_end(
      fake,
      "def f():\n"
      "  i = 0\n"
      "  while i < 50:\n"
      "    sync()\n"
      "    i = i + 1\n"
      "  end\n"
      "  textmsg(\"ticks \", i)\n"
      "  movel(pose_trans(p[0.1, 0, 0.2, 0, 0, " +
          q + "], p[0.1, 0, 0, 0, 0, " + q +
          "]), v=1.0)\n"
          "  r = get_actual_tcp_pose()\n"
          "  textmsg(r[5] > 1.5707 and r[5] < 1.5709 and r[3] * r[3] + r[4] * r[4] < 1e-12)\n"
          "end\n");
  EXPECT_EQ(fake.last_script_error(), "");
  EXPECT_EQ(fake.messages(), (std::vector<std::string>{"ticks 50", "True"}));
  ASSERT_EQ(fake.moves().size(), 1u);
  const Eigen::Vector3d expected(100 + 100 * std::cos(quarter), 100 * std::sin(quarter), 200);
  EXPECT_LT((fake.moves()[0].target_mm - expected).norm(), 1e-3);
  EXPECT_NEAR(fake.moves()[0].speed_mm_s, 1000.0, 1e-9);
}

}  // namespace
}  // namespace easel::robot
