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

}  // namespace
}  // namespace easel::robot
