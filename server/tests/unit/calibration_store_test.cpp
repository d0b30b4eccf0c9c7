#include "easel/server/calibration_store.hpp"

#include <gtest/gtest.h>

#include "easel/server/job_store.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::server {
namespace {

TEST(CalibrationStore, RecordsPersistBesideTheJobsNewestFirst) {
  testing::ScratchDir dir;
  std::int64_t colour_id = 0;
  {
    const auto jobs = open_job_store(parse_store_uri("", dir.path()));  // same file, own tables
    CalibrationStore store(dir / "easel.db");
    const auto a = store.insert("stereo", {{"rms_reprojection_px", 0.2}}, "stereo.yml", "M1: []");
    const auto b = store.insert("colour", {{"gamma", 2.2}}, "colour.yml", std::string("a\0b", 3));
    const auto c = store.insert("stereo", {{"rms_reprojection_px", 0.1}}, "stereo.yml", "x");
    colour_id = b.id;
    EXPECT_LT(a.id, b.id);
    EXPECT_LT(b.id, c.id);
    EXPECT_EQ(a.created.size(), 20u);  // 2026-01-02T03:04:05Z
    EXPECT_EQ(jobs->all().size(), 0u);
  }
  CalibrationStore store(dir / "easel.db");
  const auto list = store.list();
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[0].summary["rms_reprojection_px"], 0.1);
  EXPECT_TRUE(list[0].file.empty());  // the list carries no files
  EXPECT_EQ(store.list(1).size(), 1u);
  EXPECT_EQ(store.latest("stereo")->summary["rms_reprojection_px"], 0.1);
  EXPECT_EQ(store.latest("colour")->id, colour_id);
  EXPECT_FALSE(store.latest("canvas").has_value());
  const auto colour = store.get(colour_id);
  ASSERT_TRUE(colour.has_value());
  EXPECT_EQ(colour->file, std::string("a\0b", 3));  // a blob, byte for byte
  EXPECT_EQ(colour->kind, "colour");
  EXPECT_FALSE(store.get(999).has_value());
  EXPECT_THROW((void)store.insert("mono", {}, "x", "y"), std::invalid_argument);
}

TEST(CalibrationStore, AnUnwritablePlaceIsNamed) {
  testing::ScratchDir dir;
  try {
    CalibrationStore store(dir / "missing" / "easel.db");
    FAIL() << "opened";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace easel::server
