// Randomised mutation of a seed URDF (a bounded, deterministic stand-in for a libFuzzer run): every
// mutant must either load or be rejected with std::invalid_argument, and a loaded one must survive
// kinematics. Under ASan/UBSan this also checks for memory errors and undefined behaviour.
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "easel/sim/kinematics.hpp"
#include "easel/sim/robot_model.hpp"
#include "easel/testing/test_support.hpp"
#include "test_robots.hpp"

namespace easel::sim {
namespace {

std::string mutate(std::string text, std::mt19937& rng) {
  static const std::vector<std::string> junk = {
      "nan",   "inf",        "-1e308",       "1e308",    "",      "abc",        "0 0",
      "-0",    "1 2 3 4",    "\"",           "<",        ">",     "</link>",    "<joint",
      "&amp;", "package://", "../../../../", "floating", "fixed", "continuous", "prismatic",
      "0",     "-1"};
  const int edits = 1 + static_cast<int>(rng() % 3);
  for (int e = 0; e < edits && !text.empty(); ++e) {
    const std::size_t pos = rng() % text.size();
    const std::size_t len = 1 + rng() % 24;
    switch (rng() % 5) {
      case 0:  // delete a span
        text.erase(pos, len);
        break;
      case 1:  // duplicate a span elsewhere
        text.insert(rng() % text.size(), text.substr(pos, len));
        break;
      case 2:  // replace a quoted attribute value after pos
        if (const auto q = text.find('"', pos); q != std::string::npos) {
          const auto end = text.find('"', q + 1);
          if (end != std::string::npos) text.replace(q + 1, end - q - 1, junk[rng() % junk.size()]);
        }
        break;
      case 3:  // insert a junk token
        text.insert(pos, junk[rng() % junk.size()]);
        break;
      default:  // truncate
        text.resize(pos);
        break;
    }
  }
  return text;
}

TEST(UrdfFuzz, MutantsLoadOrFailCleanly) {
  testing::ScratchDir dir;
  std::filesystem::create_directories(dir / "meshes");
  std::ofstream(dir / "meshes" / "part.obj") << "v 0 0 0\nv 0.2 0 0\nv 0 0.2 0.4\nf 1 2 3\n";
  const std::string seed = test::three_joint_urdf();
  std::mt19937 rng(20261213);
  int loaded = 0, rejected = 0;
  for (int i = 0; i < 400; ++i) {
    const std::string text = mutate(seed, rng);
    try {
      const RobotModel model = parse_robot_model(text, dir.path());
      ++loaded;
      const auto poses = link_poses(model, std::vector<double>(model.joints.size(), 0.3));
      for (const auto& p : poses)
        EXPECT_TRUE(p.matrix().allFinite()) << text;
      for (const Link& link : model.links) {
        const KinematicChain chain(
            model, model.links[static_cast<std::size_t>(model.root_link)].name, link.name);
        EXPECT_TRUE(chain.forward(Eigen::VectorXd::Zero(chain.dof())).matrix().allFinite());
      }
    } catch (const std::invalid_argument& e) {
      ++rejected;
      EXPECT_GT(std::string(e.what()).size(), 10u);
    }
  }
  // The mutations must exercise both outcomes, or the test proves nothing.
  EXPECT_GT(loaded, 20);
  EXPECT_GT(rejected, 20);
  std::cout << "mutants: " << loaded << " loaded, " << rejected << " rejected\n";
}

}  // namespace
}  // namespace easel::sim
