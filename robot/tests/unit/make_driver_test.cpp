#include "easel/robot/make_driver.hpp"

#include <gtest/gtest.h>

namespace easel::robot {
namespace {

TEST(ArmUri, DefaultsAndExplicitPorts) {
  const auto a = parse_arm_uri("ur://192.168.1.20");
  EXPECT_EQ(a.scheme, "ur");
  EXPECT_EQ(a.host, "192.168.1.20");
  EXPECT_EQ(a.ports.dashboard, 29999);
  EXPECT_EQ(a.ports.secondary, 30002);
  EXPECT_EQ(a.ports.rtde, 30004);
  const auto b = parse_arm_uri("ur://ursim:39999,40002,40004");
  EXPECT_EQ(b.host, "ursim");
  EXPECT_EQ(b.ports.dashboard, 39999);
  EXPECT_EQ(b.ports.secondary, 40002);
  EXPECT_EQ(b.ports.rtde, 40004);
  EXPECT_EQ(parse_arm_uri("sim").scheme, "sim");
}

TEST(ArmUri, ErrorsNameTheProblem) {
  auto message = [](const std::string& uri) {
    try {
      (void)parse_arm_uri(uri);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("ur://").find("host is missing"), std::string::npos);
  EXPECT_NE(message("ur://h:1,2").find("all three ports"), std::string::npos);
  EXPECT_NE(message("ur://h:1,2,70000").find("rtde port"), std::string::npos);
  EXPECT_NE(message("ur://h:x,2,3").find("dashboard port"), std::string::npos);
  EXPECT_NE(message("franka://h").find("expected"), std::string::npos);
}

TEST(MakeDriver, SimPointsToPipelineMakeArm) {
  for (const std::string uri : {"sim", "sim:scene.json"}) {
    try {
      (void)make_driver(uri);
      FAIL() << uri << " accepted";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("pipeline::make_arm"), std::string::npos) << what;
      EXPECT_NE(what.find("--arm sim"), std::string::npos) << what;
      EXPECT_EQ(what.find("not part of this build"), std::string::npos) << what;
    }
  }
}

TEST(ArmUri, StudioQuery) {
  const auto a = parse_arm_uri("ur://10.0.0.2?studio=my studio.json");
  EXPECT_EQ(a.host, "10.0.0.2");
  EXPECT_EQ(a.studio_file, "my studio.json");
  const auto b = parse_arm_uri("ur://h:1,2,3?studio=s.json");
  EXPECT_EQ(b.ports.rtde, 3);
  EXPECT_EQ(b.studio_file, "s.json");
  auto message = [](const std::string& uri) {
    try {
      (void)parse_arm_uri(uri);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("ur://h?studi=s.json").find("unknown query parameter 'studi'"),
            std::string::npos);
  EXPECT_NE(message("ur://h?studio=").find("studio= needs a value"), std::string::npos);
  EXPECT_NE(message("ur://h?studio=a.json&speed=3").find("'speed'"), std::string::npos);
  // The port the control program connects back to, for a firewall between the arm and the PC.
  EXPECT_EQ(parse_arm_uri("ur://h?studio=s.json&motion_port=50002").motion_port, 50002);
  EXPECT_EQ(parse_arm_uri("ur://h").motion_port, 0);
  EXPECT_NE(message("ur://h?motion_port=70000").find("motion port '70000'"), std::string::npos);
}

TEST(MakeDriver, StudioFileErrorsNameTheFile) {
  try {
    (void)make_driver("ur://127.0.0.1?studio=/nonexistent/studio.json");
    FAIL() << "missing studio file accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/studio.json"), std::string::npos);
  }
}

TEST(MakeDriver, UrDriverStartsDisconnected) {
  auto driver = make_driver("ur://127.0.0.1:1,2,3");
  ASSERT_NE(driver, nullptr);
  EXPECT_EQ(driver->state().driver_state, DriverState::disconnected);
  EXPECT_EQ(driver->capabilities().degrees_of_freedom, 6);
  // Not connected: execute refuses without touching the network.
  const auto r = driver->execute(planning::Trajectory{}, {});
  EXPECT_EQ(r.status.code, ErrorCode::not_connected);
}

TEST(ArmUri, GrblOverTcpAndSerial) {
  const auto tcp = parse_arm_uri("grbl+tcp://192.168.4.1:23?studio=plotter.json&home=1");
  EXPECT_EQ(tcp.scheme, "grbl+tcp");
  EXPECT_EQ(tcp.host, "192.168.4.1");
  EXPECT_EQ(tcp.port, 23);
  EXPECT_EQ(tcp.studio_file, "plotter.json");
  EXPECT_TRUE(tcp.home);
  EXPECT_FALSE(tcp.unlock);
  const auto serial = parse_arm_uri("grbl:///dev/ttyUSB0?baud=57600&unlock=true&travel=positive");
  EXPECT_EQ(serial.scheme, "grbl");
  EXPECT_EQ(serial.device, "/dev/ttyUSB0");
  EXPECT_EQ(serial.baud, 57600);
  EXPECT_TRUE(serial.unlock);
  EXPECT_EQ(serial.travel, GrblTravel::positive);
  EXPECT_EQ(parse_arm_uri("grbl:///dev/ttyACM0").baud, 115200);
  EXPECT_EQ(parse_arm_uri("grbl+tcp://h:23?travel=unchecked").travel, GrblTravel::unchecked);
}

TEST(ArmUri, GrblErrorsNameTheProblem) {
  auto message = [](const std::string& uri) {
    try {
      (void)parse_arm_uri(uri);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("grbl+tcp://host").find("expected grbl+tcp://HOST:PORT"), std::string::npos);
  EXPECT_NE(message("grbl+tcp://host:0").find("GRBL port '0'"), std::string::npos);
  EXPECT_NE(message("grbl://ttyUSB0").find("serial device path"), std::string::npos);
  EXPECT_NE(message("grbl+tcp://h:23?baud=9600").find("unknown query parameter 'baud'"),
            std::string::npos);  // a TCP link has no baud rate
  EXPECT_NE(message("grbl+tcp://h:23?motion_port=5").find("'motion_port'"), std::string::npos);
  EXPECT_NE(message("grbl:///dev/ttyUSB0?home=yes").find("home='yes' is not 1, 0"),
            std::string::npos);
  EXPECT_NE(message("grbl:///dev/ttyUSB0?travel=up").find("travel='up'"), std::string::npos);
  EXPECT_NE(message("ur://h?home=1").find("unknown query parameter 'home'"), std::string::npos);
}

TEST(MakeDriver, GrblDriverStartsDisconnectedAndRefusesABadBaudRate) {
  auto driver = make_driver("grbl+tcp://127.0.0.1:1");
  ASSERT_NE(driver, nullptr);
  EXPECT_EQ(driver->state().driver_state, DriverState::disconnected);
  EXPECT_EQ(driver->capabilities().degrees_of_freedom, 3);
  EXPECT_EQ(driver->execute(planning::Trajectory{}, {}).status.code, ErrorCode::not_connected);
  EXPECT_EQ(driver->connect().code, ErrorCode::connection_failed);  // nothing listens on port 1
  try {
    (void)make_driver("grbl:///dev/ttyUSB0?baud=12345");
    FAIL() << "baud 12345 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("baud rate 12345"), std::string::npos) << e.what();
  }
  // A serial device that is not there is refused on connect, naming it.
  auto missing = make_driver("grbl:///nonexistent/ttyUSB9");
  const Status s = missing->connect();
  EXPECT_EQ(s.code, ErrorCode::connection_failed);
  EXPECT_NE(s.message.find("/nonexistent/ttyUSB9"), std::string::npos) << s.message;
}

}  // namespace
}  // namespace easel::robot
