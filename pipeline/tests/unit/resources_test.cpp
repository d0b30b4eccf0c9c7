#include "easel/pipeline/resources.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "easel/testing/test_support.hpp"

namespace easel::pipeline {
namespace {

TEST(Resources, FindsTheBundledSampleInTheSourceTree) {
  const auto path = find_resource("assets/samples/vase/left.jpg");
  EXPECT_TRUE(std::filesystem::is_regular_file(path)) << path;
}

TEST(Resources, EnvironmentFolderComesFirst) {
  testing::ScratchDir dir("resources");
  std::filesystem::create_directories(dir.path() / "assets/samples/vase");
  std::ofstream(dir.path() / "assets/samples/vase/left.jpg") << "x";
  ASSERT_EQ(setenv("EASEL_RESOURCE_DIR", dir.path().c_str(), 1), 0);
  const auto path = find_resource("assets/samples/vase/left.jpg");
  unsetenv("EASEL_RESOURCE_DIR");
  EXPECT_EQ(path, dir.path() / "assets/samples/vase/left.jpg");
}

TEST(Resources, MissingResourceNamesEveryPlaceLooked) {
  try {
    (void)find_resource("assets/no-such-thing.json");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("assets/no-such-thing.json"), std::string::npos) << what;
    EXPECT_NE(what.find("EASEL_RESOURCE_DIR"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace easel::pipeline
