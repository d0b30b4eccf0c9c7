#include "easel/pipeline/job_directory.hpp"

#include <gtest/gtest.h>

#include "easel/testing/test_support.hpp"

namespace easel::pipeline {
namespace {

TEST(JobDirectory, AtomicWriteLeavesNoTemporaryFiles) {
  testing::ScratchDir tmp;
  JobDirectory dir(tmp.path());
  dir.write_json("a.json", {{"x", 1}});
  dir.write_json("a.json", {{"x", 2}});
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(tmp.path())) {
    ++files;
    EXPECT_EQ(e.path().filename(), "a.json");
  }
  EXPECT_EQ(files, 1);
  EXPECT_EQ(dir.read_json("a.json")["x"], 2);
}

TEST(JobDirectory, ImagesRoundTripLosslessly) {
  testing::ScratchDir tmp;
  cv::Mat img(7, 5, CV_16UC1);
  cv::randu(img, 0, 65535);
  {
    JobDirectory dir(tmp.path());
    dir.write_image("d.png", img);
  }
  const JobDirectory fresh(tmp.path());  // no cache: reads the file
  const cv::Mat back = fresh.read_image("d.png");
  ASSERT_EQ(back.type(), CV_16UC1);
  EXPECT_EQ(cv::norm(back, img, cv::NORM_INF), 0.0);
}

TEST(JobDirectory, RejectsNamesThatLeaveTheFolder) {
  testing::ScratchDir tmp;
  const JobDirectory dir(tmp.path());
  EXPECT_THROW((void)dir.path("../x.png"), std::invalid_argument);
  EXPECT_THROW((void)dir.path("a/b.png"), std::invalid_argument);
  EXPECT_THROW((void)dir.path(".hidden"), std::invalid_argument);
  EXPECT_THROW((void)dir.path(""), std::invalid_argument);
  EXPECT_NO_THROW((void)dir.path("rough_mask.png"));
}

TEST(JobDirectory, WriteIntoMissingFolderFailsWithPath) {
  testing::ScratchDir tmp;
  try {
    write_file_atomic(tmp.path() / "no" / "such" / "f.txt", std::string("x"));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("f.txt"), std::string::npos);
  }
}

}  // namespace
}  // namespace easel::pipeline
