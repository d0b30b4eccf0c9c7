#include "easel/sim/robot_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "easel/testing/test_support.hpp"
#include "test_robots.hpp"

namespace easel::sim {
namespace {

namespace fs = std::filesystem;

class RobotModelTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(dir_ / "meshes");
    std::ofstream(dir_ / "meshes" / "part.obj") << "v 0 0 0\nv 0.2 0 0\nv 0 0.2 0.4\nf 1 2 3\n";
  }
  std::string error_of(const std::string& urdf) {
    try {
      (void)parse_robot_model(urdf, dir_.path());
    } catch (const std::invalid_argument& e) {
      std::cout << "  error: " << e.what() << "\n";
      return e.what();
    }
    return "";
  }
  testing::ScratchDir dir_;
};

TEST_F(RobotModelTest, ReadsLinksJointsGeometryAndInertia) {
  const RobotModel model = parse_robot_model(test::three_joint_urdf(), dir_.path());
  EXPECT_EQ(model.name, "tri");
  ASSERT_EQ(model.links.size(), 5u);
  ASSERT_EQ(model.joints.size(), 4u);
  EXPECT_EQ(model.links[static_cast<std::size_t>(model.root_link)].name, "base");

  const Link& upper = model.links[static_cast<std::size_t>(model.link_index("upper"))];
  ASSERT_EQ(upper.visuals.size(), 1u);
  const auto* mesh = std::get_if<MeshShape>(&upper.visuals[0].shape);
  ASSERT_NE(mesh, nullptr);
  EXPECT_NEAR(mesh->mesh.max_corner().z(), 0.2, 1e-6);  // scale 0.5 applied
  EXPECT_NEAR(upper.visuals[0].origin.translation().z(), 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(upper.visuals[0].rgba[0], 1.0);
  EXPECT_DOUBLE_EQ(upper.visuals[0].rgba[1], 0.0);
  ASSERT_EQ(upper.collisions.size(), 1u);
  EXPECT_DOUBLE_EQ(std::get<CylinderShape>(upper.collisions[0].shape).length, 0.4);
  EXPECT_DOUBLE_EQ(upper.inertial.mass, 2.0);
  EXPECT_DOUBLE_EQ(upper.inertial.inertia(2, 2), 0.002);

  const Joint& j1 = model.joints[static_cast<std::size_t>(model.joint_index("j1"))];
  EXPECT_EQ(j1.type, JointType::revolute);
  EXPECT_DOUBLE_EQ(j1.limits.lower, -2.5);
  EXPECT_DOUBLE_EQ(j1.limits.upper, 2.5);
  EXPECT_DOUBLE_EQ(j1.limits.effort, 50.0);
  EXPECT_DOUBLE_EQ(j1.damping, 0.5);
  const Joint& j2 = model.joints[static_cast<std::size_t>(model.joint_index("j2"))];
  EXPECT_EQ(j2.type, JointType::continuous);
  EXPECT_TRUE(std::isinf(j2.limits.upper));
  EXPECT_NEAR(j2.axis.norm(), 1.0, 1e-12);  // normalised from (0 2 0)
  EXPECT_EQ(model.joints[static_cast<std::size_t>(model.joint_index("j3"))].type,
            JointType::prismatic);
  EXPECT_EQ(model.joints[static_cast<std::size_t>(model.joint_index("tip_joint"))].type,
            JointType::fixed);
}

TEST_F(RobotModelTest, LoadsFromFileRelativeToIt) {
  std::ofstream(dir_ / "tri.urdf") << test::three_joint_urdf();
  EXPECT_EQ(load_robot_model(dir_ / "tri.urdf").joints.size(), 4u);
  EXPECT_THROW((void)load_robot_model(dir_ / "absent.urdf"), std::invalid_argument);
}

TEST_F(RobotModelTest, MissingMeshNamesLinkAndFile) {
  const std::string e = error_of(test::three_joint_urdf("meshes/nothere.stl"));
  EXPECT_NE(e.find("link 'upper'"), std::string::npos) << e;
  EXPECT_NE(e.find("nothere.stl"), std::string::npos) << e;
}

TEST_F(RobotModelTest, UnknownAndUnsupportedJointTypesNameTheJoint) {
  const std::string unknown = error_of(test::three_joint_urdf("meshes/part.obj", "hinge"));
  EXPECT_NE(unknown.find("j2"), std::string::npos) << unknown;
  const std::string floating = error_of(test::three_joint_urdf("meshes/part.obj", "floating"));
  EXPECT_NE(floating.find("j2"), std::string::npos) << floating;
  EXPECT_NE(floating.find("floating"), std::string::npos) << floating;
}

TEST_F(RobotModelTest, ZeroMassMovingLinkIsNamed) {
  const std::string e = error_of(test::three_joint_urdf("meshes/part.obj", "continuous", "0"));
  EXPECT_NE(e.find("link 'fore'"), std::string::npos) << e;
  EXPECT_NE(e.find("zero mass"), std::string::npos) << e;
}

TEST_F(RobotModelTest, LoopIsRejected) {
  std::string urdf = test::three_joint_urdf();
  const std::string close_loop =
      R"(<joint name="back" type="fixed"><parent link="slider"/><child link="upper"/></joint></robot>)";
  urdf.replace(urdf.rfind("</robot>"), 8, close_loop);
  const std::string e = error_of(urdf);
  EXPECT_FALSE(e.empty());
  EXPECT_NE(e.find("upper"), std::string::npos) << e;
}

// A joint that makes the root a child leaves no root: urdfdom then returns null after linking the
// links into a cycle, which leaked (found by fuzz/urdf_fuzz.cpp; the ASan build checks the leak).
TEST_F(RobotModelTest, LoopThroughTheRootIsRejectedWithoutLeaking) {
  std::string urdf = test::three_joint_urdf();
  const std::string close_loop =
      R"(<joint name="back" type="fixed"><parent link="slider"/><child link="base"/></joint></robot>)";
  urdf.replace(urdf.rfind("</robot>"), 8, close_loop);
  const std::string e = error_of(urdf);
  EXPECT_NE(e.find("root"), std::string::npos) << e;
  std::string dangling = test::three_joint_urdf();
  dangling.replace(
      dangling.rfind("</robot>"), 8,
      R"(<joint name="ghost" type="fixed"><parent link="slider"/><child link="nowhere"/></joint></robot>)");
  const std::string d = error_of(dangling);
  EXPECT_NE(d.find("nowhere"), std::string::npos) << d;
}

// A joint whose parent is its own child, then (by name) a joint without a parent: urdfdom parses
// both, links the first into a cycle, refuses the second while linking, and the cycle leaked
// (found by fuzz/urdf_fuzz.cpp; the ASan build checks the leak).
TEST_F(RobotModelTest, AJointOntoItselfOrWithoutParentIsRejectedWithoutLeaking) {
  const std::string self_then_orphan =
      R"(<robot name="r"><link name="a"/><link name="b"/>)"
      R"(<joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>)"
      R"(<joint name="j2" type="fixed"><parent link="b"/><child link="b"/></joint>)"
      R"(<joint name="j3" type="fixed"></joint></robot>)";
  const std::string e = error_of(self_then_orphan);
  EXPECT_NE(e.find("j2"), std::string::npos) << e;
  EXPECT_NE(e.find("same link 'b'"), std::string::npos) << e;

  const std::string orphan =
      R"(<robot name="r"><link name="a"/><link name="b"/>)"
      R"(<joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>)"
      R"(<joint name="j3" type="fixed"><child link="b"/></joint></robot>)";
  const std::string o = error_of(orphan);
  EXPECT_NE(o.find("joint 'j3': no parent link"), std::string::npos) << o;
}

// TinyXML skips a UTF-8 lead byte's whole sequence unchecked: one cut short by the end of the text
// made it read past the buffer (found by fuzz/urdf_fuzz.cpp). Such text is refused first.
TEST_F(RobotModelTest, TextThatIsNotUtf8IsRefusedBeforeAnyXmlParser) {
  const std::string base = test::three_joint_urdf();
  const std::string cut = error_of(base + "\xe6");
  EXPECT_NE(cut.find("not UTF-8"), std::string::npos) << cut;
  EXPECT_NE(cut.find("cut short"), std::string::npos) << cut;
  EXPECT_NE(cut.find("byte " + std::to_string(base.size())), std::string::npos) << cut;
  EXPECT_NE(error_of(base + std::string(1, '\0') + "x").find("NUL"), std::string::npos);
  EXPECT_NE(error_of("<robot name='\xe6rt'/>").find("incomplete"), std::string::npos);
  EXPECT_NE(error_of("<robot name='\xc0\x80'/>").find("lead byte"), std::string::npos);
  // Well-formed multi-byte names still parse (or fail for URDF reasons, not encoding ones).
  std::string named = base;
  named.replace(named.find("name=\"base\""), 11, "name=\"b\xc3\xa4se\"");
  EXPECT_EQ(error_of(named).find("UTF-8"), std::string::npos);
}

TEST_F(RobotModelTest, MalformedXmlAndBadLimitsAreErrors) {
  EXPECT_FALSE(error_of("<robot name='x'><link name='a'>").empty());
  EXPECT_FALSE(error_of("not xml at all").empty());
  std::string urdf = test::three_joint_urdf();
  urdf.replace(urdf.find(R"(lower="-2.5" upper="2.5")"), 24, R"(lower="2.5" upper="-2.5")");
  const std::string e = error_of(urdf);
  EXPECT_NE(e.find("j1"), std::string::npos) << e;
}

}  // namespace
}  // namespace easel::sim
