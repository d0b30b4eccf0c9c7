// The fake GRBL behaves as GRBL documents, checked over its TCP port with a raw client: the RX
// buffer, the planner, G4 synchronisation, status reports, feed hold, reset, alarms and errors.

#include "easel/robot/testing/fake_grbl.hpp"

#include <gtest/gtest.h>

#include <thread>

#include "../../src/grbl_link.hpp"
#include "easel/robot/grbl_protocol.hpp"

namespace easel::robot {
namespace {

using namespace std::chrono_literals;
using testing::FakeGrbl;
using testing::FakeGrblOptions;

class RawClient {
 public:
  explicit RawClient(const FakeGrbl& fake) { link_.open_tcp("127.0.0.1", fake.port(), 1000ms); }
  void send(const std::string& bytes) { link_.write(bytes, 1000ms); }
  /// Lines until one satisfies `done` (returned last), or throws after `timeout`.
  std::vector<std::string> until(const std::function<bool(const std::string&)>& done,
                                 std::chrono::milliseconds timeout = 2000ms) {
    std::vector<std::string> got;
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      for (auto& line : reader_.feed(link_.read_some(5ms))) {
        got.push_back(line);
        if (done(line)) return got;
      }
    }
    throw std::runtime_error("no expected line; last: " + (got.empty() ? "-" : got.back()));
  }
  std::string reply(const std::string& line) {
    send(line + "\n");
    return until([](const std::string& l) {
             return l == "ok" || l.rfind("error:", 0) == 0 || l.rfind("ALARM:", 0) == 0;
           })
        .back();
  }
  grbl::Status status() {
    send("?");
    const auto lines = until([](const std::string& l) { return l.front() == '<'; });
    return *grbl::parse_status(lines.back()).status;
  }

 private:
  robot::detail::GrblLink link_;
  grbl::LineReader reader_;
};

FakeGrblOptions scaled(double time_scale) {
  FakeGrblOptions o;
  o.time_scale = time_scale;
  return o;
}

bool is_ok(const std::string& l) {
  return l == "ok";
}

TEST(FakeGrbl, AnOverfullRxBufferIsAViolation) {
  FakeGrbl fake(scaled(20.0));
  RawClient c(fake);
  // A slow move fills the planner; then more than 128 bytes without waiting for answers.
  EXPECT_EQ(c.reply("G1X-1F1"), "ok");
  for (int i = 0; i < 20; ++i)
    c.send("G1X-" + std::to_string(2 + i) + "\n");
  std::this_thread::sleep_for(50ms);
  for (int i = 0; i < 20; ++i)
    c.send("G1X-" + std::to_string(30 + i) + "Y-1Z-1\n");
  std::this_thread::sleep_for(50ms);
  const auto v = fake.violations();
  ASSERT_FALSE(v.empty());
  EXPECT_NE(v.front().find("RX buffer overflow"), std::string::npos) << v.front();
  EXPECT_EQ(fake.max_rx_fill(), 128u);
}

TEST(FakeGrbl, StatusReportsParseAndCarryTheBufferState) {
  FakeGrblOptions o;
  o.settings[10] = 3;  // MPos + Bf
  o.start_mm = Eigen::Vector3d(-1.0, -2.0, -3.0);
  FakeGrbl fake(o);
  RawClient c(fake);
  const grbl::Status s = c.status();
  EXPECT_EQ(s.state, grbl::State::idle);
  ASSERT_TRUE(s.machine_mm);
  EXPECT_TRUE(s.machine_mm->isApprox(o.start_mm));
  EXPECT_EQ(s.planner_blocks_free, 15);
  EXPECT_EQ(s.rx_bytes_free, 128);
  EXPECT_TRUE(s.work_offset_mm);  // the first report after connecting
  fake.set_pins("H");
  EXPECT_EQ(c.status().pins, "H");
}

TEST(FakeGrbl, APlannerOf16BlocksHoldsBackTheSeventeenthLine) {
  FakeGrbl fake(scaled(1.0));
  RawClient c(fake);
  for (int i = 1; i <= 16; ++i)
    EXPECT_EQ(c.reply("G1X-" + std::to_string(i) + "F6"), "ok");  // 0.1 mm/s: minutes each
  c.send("G1X-17\n");
  EXPECT_THROW(c.until(is_ok, 200ms), std::runtime_error);  // waits for a free block
  EXPECT_EQ(c.status().state, grbl::State::run);
}

TEST(FakeGrbl, G4IsAnsweredOnlyWhenEveryMotionBeforeItHasFinished) {
  FakeGrbl fake(scaled(10.0));
  RawClient c(fake);
  EXPECT_EQ(c.reply("G53G1X-10F600"), "ok");  // 10 mm at 10 mm/s: 1 s simulated, 0.1 s real
  c.send("G4P0.01\n");
  c.until(is_ok);
  const auto moves = fake.moves();
  ASSERT_EQ(moves.size(), 1u);
  EXPECT_TRUE(moves[0].completed);
  EXPECT_NEAR(fake.position_mm().x(), -10.0, 1e-9);
  EXPECT_GE(fake.sim_time_s(), 1.0);
}

TEST(FakeGrbl, FeedHoldDeceleratesThenHoldsAndCycleStartResumes) {
  FakeGrbl fake(scaled(1.0));
  RawClient c(fake);
  EXPECT_EQ(c.reply("G53G1X-100F3600"), "ok");  // 60 mm/s
  std::this_thread::sleep_for(100ms);
  c.send("!");
  std::this_thread::sleep_for(100ms);  // 60 mm/s at 2000 mm/s²: 30 ms to stop
  const grbl::Status held = c.status();
  EXPECT_EQ(held.state, grbl::State::hold);
  EXPECT_EQ(held.substate, 0);
  std::this_thread::sleep_for(50ms);
  EXPECT_NEAR(c.status().machine_mm->x(), held.machine_mm->x(), 1e-9);  // it stays put
  c.send("~");
  std::this_thread::sleep_for(20ms);
  EXPECT_EQ(c.status().state, grbl::State::run);
  bool completed = false;
  for (const auto& e : fake.events())
    completed = completed || e.what == "hold_complete";
  EXPECT_TRUE(completed);
}

TEST(FakeGrbl, SoftResetInMotionRaisesAlarm3AndAtRestKeepsThePosition) {
  FakeGrbl fake(scaled(1.0));
  RawClient c(fake);
  EXPECT_EQ(c.reply("G53G1X-100F600"), "ok");
  std::this_thread::sleep_for(50ms);
  c.send(std::string(1, grbl::kSoftReset));
  const auto lines =
      c.until([](const std::string& l) { return l.rfind("[MSG:'$H'|'$X' to unlock]", 0) == 0; });
  EXPECT_NE(std::find(lines.begin(), lines.end(), "ALARM:3"), lines.end());
  EXPECT_NE(std::find(lines.begin(), lines.end(), "Grbl 1.1h ['$' for help]"), lines.end());
  EXPECT_EQ(c.status().state, grbl::State::alarm);
  EXPECT_EQ(c.reply("G1X-1F100"), "error:9");  // G-code locked
  EXPECT_EQ(c.reply("$X"), "ok");
  const Eigen::Vector3d kept = *c.status().machine_mm;
  c.send("!");
  std::this_thread::sleep_for(10ms);
  c.send(std::string(1, grbl::kSoftReset));  // at rest (Hold:0): no alarm
  c.until([](const std::string& l) { return l.rfind("Grbl ", 0) == 0; });
  const grbl::Status after = c.status();
  EXPECT_EQ(after.state, grbl::State::idle);
  EXPECT_TRUE(after.machine_mm->isApprox(kept));
}

TEST(FakeGrbl, ErrorsAndAlarmsAreGrbls) {
  FakeGrblOptions o;
  o.settings[20] = 1;  // soft limits
  FakeGrbl fake(o);
  RawClient c(fake);
  EXPECT_EQ(c.reply("G1X-1"), "error:22");  // no feed rate yet
  EXPECT_EQ(c.reply("M3S1000"), "error:20");
  EXPECT_EQ(c.reply("G4"), "error:28");
  EXPECT_EQ(c.reply("G1" + std::string(85, '0')), "error:11");
  EXPECT_EQ(c.reply("$H"), "error:5");  // homing disabled
  EXPECT_EQ(c.reply("$Q"), "error:3");
  EXPECT_EQ(c.reply("G53G0X10"), "ALARM:2");  // outside [-400, 0]
  EXPECT_EQ(c.status().state, grbl::State::alarm);
  EXPECT_EQ(c.reply("$X"), "ok");
  fake.raise_alarm(1);
  c.until([](const std::string& l) { return l == "ALARM:1"; });
  EXPECT_EQ(c.reply("G0X-1"), "error:9");
}

TEST(FakeGrbl, HomingAndSettingsAnswerAsGrblDoes) {
  FakeGrblOptions o;
  o.settings[22] = 1;
  o.start_in_alarm = true;
  o.start_mm = Eigen::Vector3d(-50, -50, -50);
  FakeGrbl fake(o);
  RawClient c(fake);
  EXPECT_EQ(c.status().state, grbl::State::alarm);
  c.send("$$\n");
  const auto lines = c.until(is_ok);
  EXPECT_NE(std::find(lines.begin(), lines.end(), "$130=400"), lines.end());
  EXPECT_NE(std::find(lines.begin(), lines.end(), "$11=0.010"), lines.end());
  EXPECT_EQ(c.reply("$H"), "ok");
  const grbl::Status s = c.status();
  EXPECT_EQ(s.state, grbl::State::idle);
  EXPECT_TRUE(s.machine_mm->isZero());
}

}  // namespace
}  // namespace easel::robot
