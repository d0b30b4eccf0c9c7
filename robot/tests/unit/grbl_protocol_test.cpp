// GRBL 1.1 protocol pieces: codes, status reports, line kinds, settings, character counting.

#include "easel/robot/grbl_protocol.hpp"

#include <gtest/gtest.h>

namespace easel::robot::grbl {
namespace {

TEST(GrblCodes, ErrorsAndAlarmsAreNamedAsGrblDocumentsThem) {
  ASSERT_TRUE(error_code(22));
  EXPECT_EQ(error_code(22)->name, "Undefined feed rate");
  EXPECT_EQ(error_code(9)->name, "G-code lock");
  EXPECT_FALSE(error_code(18));  // 18 and 19 are not used
  EXPECT_FALSE(error_code(39));
  ASSERT_TRUE(alarm_code(1));
  EXPECT_EQ(alarm_code(1)->name, "Hard limit");
  EXPECT_EQ(alarm_code(3)->name, "Abort during cycle");
  EXPECT_FALSE(alarm_code(11));
  EXPECT_EQ(describe_error(20).rfind("error:20 (Unsupported command: ", 0), 0u);
  EXPECT_EQ(describe_alarm(2).rfind("ALARM:2 (Soft limit: ", 0), 0u);
  EXPECT_EQ(describe_alarm(42), "ALARM:42 (undocumented)");
  for (int c = 1; c <= 38; ++c) {
    if (c == 18 || c == 19) continue;
    EXPECT_TRUE(error_code(c)) << c;
  }
}

TEST(GrblStatus, ParsesTheDocumentedFields) {
  const auto p = parse_status(
      "<Hold:1|MPos:-10.500,2.000,-3.250|Bf:15,128|Ln:99|FS:1500,0|Pn:XP|WCO:1.000,2.000,3.000|"
      "Ov:100,100,100>");
  ASSERT_TRUE(p.status) << p.error;
  const Status& s = *p.status;
  EXPECT_EQ(s.state, State::hold);
  EXPECT_EQ(s.substate, 1);
  EXPECT_FALSE(s.at_rest());
  ASSERT_TRUE(s.machine_mm);
  EXPECT_DOUBLE_EQ(s.machine_mm->x(), -10.5);
  EXPECT_DOUBLE_EQ(s.machine_mm->z(), -3.25);
  EXPECT_EQ(s.planner_blocks_free, 15);
  EXPECT_EQ(s.rx_bytes_free, 128);
  EXPECT_EQ(s.line_number, 99);
  EXPECT_DOUBLE_EQ(*s.feed_mm_min, 1500.0);
  EXPECT_DOUBLE_EQ(*s.spindle_rpm, 0.0);
  EXPECT_EQ(s.pins, "XP");
  ASSERT_TRUE(s.work_offset_mm);
  EXPECT_DOUBLE_EQ(s.work_offset_mm->y(), 2.0);
}

TEST(GrblStatus, HoldCompleteAndIdleAreAtRest) {
  EXPECT_TRUE(parse_status("<Hold:0|MPos:0,0,0|FS:0,0>").status->at_rest());
  EXPECT_TRUE(parse_status("<Idle|MPos:0.000,0.000,0.000|FS:0,0>").status->at_rest());
  EXPECT_FALSE(parse_status("<Run|MPos:0,0,0|F:500>").status->at_rest());
  EXPECT_FALSE(parse_status("<Alarm|MPos:0,0,0>").status->at_rest());
  EXPECT_TRUE(parse_status("<Door:1|MPos:0,0,0>").status->at_rest());   // stopped, ajar
  EXPECT_FALSE(parse_status("<Door:2|MPos:0,0,0>").status->at_rest());  // still retracting
  EXPECT_FALSE(parse_status("<Hold:1|MPos:0,0,0>").status->at_rest());
}

TEST(GrblStatus, WorkPositionNeedsTheOffsetForTheMachinePosition) {
  PositionTracker tracker;
  const Status first = *parse_status("<Run|WPos:1.000,1.000,1.000|FS:10,0>").status;
  EXPECT_FALSE(tracker.machine_position(first));  // no WCO seen yet
  const Status second = *parse_status("<Run|WPos:1,1,1|FS:10,0|WCO:-5,-6,-7>").status;
  EXPECT_TRUE(tracker.machine_position(second)->isApprox(Eigen::Vector3d(-4, -5, -6)));
  const Status third = *parse_status("<Run|WPos:2,2,2|FS:10,0>").status;
  EXPECT_TRUE(tracker.machine_position(third)->isApprox(Eigen::Vector3d(-3, -4, -5)));
}

TEST(GrblStatus, MalformedReportsAreNamed) {
  EXPECT_NE(parse_status("Idle|MPos:0,0,0").error.find("not a status report"), std::string::npos);
  EXPECT_NE(parse_status("<Dancing|MPos:0,0,0>").error.find("unknown machine state 'Dancing'"),
            std::string::npos);
  EXPECT_NE(parse_status("<Idle|MPos:0,x,0>").error.find("malformed MPos"), std::string::npos);
  EXPECT_NE(parse_status("<Idle|FS:0,0>").error.find("without MPos or WPos"), std::string::npos);
  EXPECT_NE(parse_status("<Idle|MPos:0,0,0|Bf:15>").error.find("malformed Bf"), std::string::npos);
  EXPECT_NE(parse_status("<Idle|MPos:0,0,0|Pn:Q>").error.find("malformed Pn"), std::string::npos);
  // A field a later GRBL adds is skipped.
  EXPECT_TRUE(parse_status("<Idle|MPos:0,0,0|Zz:7>").status);
}

TEST(GrblMessages, LinesAreClassified) {
  EXPECT_EQ(classify("ok").kind, MessageKind::ok);
  const Message e = classify("error:22");
  EXPECT_EQ(e.kind, MessageKind::error);
  EXPECT_EQ(e.code, 22);
  const Message a = classify("ALARM:3");
  EXPECT_EQ(a.kind, MessageKind::alarm);
  EXPECT_EQ(a.code, 3);
  EXPECT_EQ(classify("<Idle|MPos:0,0,0>").kind, MessageKind::status);
  EXPECT_EQ(classify("Grbl 1.1h ['$' for help]").kind, MessageKind::welcome);
  EXPECT_EQ(classify("[MSG:'$H'|'$X' to unlock]").kind, MessageKind::feedback);
  EXPECT_EQ(classify(">G54G20:ok").kind, MessageKind::startup);  // not the stream's ok
  const Message s = classify("$130=300.000");
  EXPECT_EQ(s.kind, MessageKind::setting);
  EXPECT_EQ(s.code, 130);
  EXPECT_DOUBLE_EQ(s.value, 300.0);
  EXPECT_EQ(classify("$N0=").kind, MessageKind::other);
  EXPECT_EQ(classify("error:x").kind, MessageKind::other);
  EXPECT_EQ(classify("").kind, MessageKind::empty);
}

TEST(GrblLineReader, SplitsCrLfAcrossChunksAndBoundsLines) {
  LineReader reader(16);
  EXPECT_TRUE(reader.feed("o").empty());
  auto lines = reader.feed("k\r\nerror:2");
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0], "ok");
  lines = reader.feed("0\r\n");
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0], "error:20");
  EXPECT_FALSE(reader.overlong());
  (void)reader.feed(std::string(40, 'x'));
  EXPECT_TRUE(reader.overlong());
}

TEST(GrblStreamWindow, CountsTheBytesOfUnansweredLinesAsInterfaceMdDescribes) {
  // interface.md's example: lines of 25, 40, 31, 58 and 20 characters into 128 bytes.
  StreamWindow w(128);
  w.sent(25, 0);
  w.sent(40, 1);
  w.sent(31, 2);
  EXPECT_FALSE(w.fits(58));  // 96 + 58 > 128
  EXPECT_EQ(w.answered(), 0);
  EXPECT_FALSE(w.fits(58));  // 71 + 58 = 129
  EXPECT_EQ(w.answered(), 1);
  EXPECT_TRUE(w.fits(58));
  w.sent(58, 3);
  EXPECT_TRUE(w.fits(20));
  w.sent(20, 4);
  EXPECT_EQ(w.in_flight_bytes(), 109u);
  EXPECT_EQ(w.lines_waiting(), 3u);
  EXPECT_THROW(w.sent(20, 5), std::logic_error);
  EXPECT_EQ(w.answered(), 2);
  EXPECT_EQ(w.answered(), 3);
  EXPECT_EQ(w.answered(), 4);
  EXPECT_FALSE(w.answered());  // an ok nobody asked for
  EXPECT_TRUE(w.fits(128));
  EXPECT_FALSE(w.fits(129));
}

}  // namespace
}  // namespace easel::robot::grbl
