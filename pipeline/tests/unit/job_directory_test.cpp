#include "easel/pipeline/job_directory.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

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

// Written behind the caller: the images are there for the caller's reads at once and on disk
// once finish_writes() returns; an image that cannot be encoded is the error finish_writes()
// throws, after the other writes ended.
TEST(JobDirectory, ImagesWrittenBehindAreOnDiskAfterFinishWrites) {
  testing::ScratchDir tmp;
  JobDirectory dir(tmp.path());
  dir.set_write_behind(true);
  std::vector<cv::Mat> images;
  for (int i = 0; i < 6; ++i) {
    images.emplace_back(120, 160, CV_8UC3, cv::Scalar(i * 40, 10, 200 - i * 30));
    dir.write_image("img" + std::to_string(i) + ".png", images.back());
  }
  EXPECT_TRUE(dir.has("img3.png"));
  EXPECT_EQ(cv::norm(dir.read_image("img3.png"), images[3], cv::NORM_INF), 0.0);
  dir.finish_writes();
  const JobDirectory fresh(tmp.path());
  for (int i = 0; i < 6; ++i) {
    const cv::Mat back = fresh.read_image("img" + std::to_string(i) + ".png");
    EXPECT_EQ(cv::norm(back, images[static_cast<std::size_t>(i)], cv::NORM_INF), 0.0) << i;
  }
  EXPECT_GT(dir.io_times().encode_ms, 0.0);
  EXPECT_GT(dir.io_times().write_ms, 0.0);

  dir.write_image("fine.png", images[0]);
  dir.write_image("empty.png", cv::Mat());  // cannot be encoded
  EXPECT_THROW(dir.finish_writes(), std::runtime_error);
  EXPECT_TRUE(std::filesystem::exists(tmp.path() / "fine.png"));
  EXPECT_NO_THROW(dir.finish_writes());  // nothing left
}

TEST(JobDirectory, TheTemporariesOfCutWritesAreRemovedAndNothingElse) {
  testing::ScratchDir tmp;
  for (const char* name : {".left.png.tmp-a1B2c3", "left.png", ".hidden", ".x.tmp-toolong1",
                           "notes.tmp-abcdef", ".manifest.json.tmp-Zz9Yy8"}) {
    write_file_atomic(tmp.path() / name, std::string("x"));
  }
  EXPECT_EQ(remove_unfinished_writes(tmp.path()), 2U);
  std::vector<std::string> left;
  for (const auto& e : std::filesystem::directory_iterator(tmp.path())) {
    left.push_back(e.path().filename().string());
  }
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{".hidden", ".x.tmp-toolong1", "left.png",
                                            "notes.tmp-abcdef"}));
}

}  // namespace
}  // namespace easel::pipeline
