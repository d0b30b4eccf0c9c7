#include "easel/pipeline/params.hpp"

#include <gtest/gtest.h>

namespace easel::pipeline {
namespace {

struct Options {
  int disparities = 64;
  double margin = 1.5;
  bool fill = false;
  std::string mode = "sgbm";
};

nlohmann::json read(const nlohmann::json& section, Options& o) {
  ParamReader r(section, "disparity");
  r.read<int>(
      "disparities", o.disparities, [](const int& v) { return v > 0 && v % 16 == 0; },
      "a positive multiple of 16");
  r.read<double>("margin", o.margin);
  r.read<bool>("fill", o.fill);
  r.read<std::string>("mode", o.mode);
  r.finish();
  return r.resolved();
}

TEST(ParamReader, FillsDefaultsIntoResolved) {
  Options o;
  const auto resolved = read(nlohmann::json(), o);
  EXPECT_EQ(resolved["disparities"], 64);
  EXPECT_EQ(resolved["mode"], "sgbm");
  EXPECT_EQ(resolved["fill"], false);
}

// An integer parameter given as 1e300 or 2^40 was converted unchecked (undefined behaviour for
// the float; found by fuzz/params_fuzz.cpp). Both are refused naming the field.
TEST(ParamReader, RefusesIntegersThatDoNotFit) {
  for (const nlohmann::json& bad : {nlohmann::json(1e300), nlohmann::json(1LL << 40),
                                    nlohmann::json(-(1LL << 40)), nlohmann::json(16.5)}) {
    Options o;
    try {
      (void)read({{"disparities", bad}}, o);
      FAIL() << "accepted " << bad.dump();
    } catch (const ParamError& e) {
      EXPECT_EQ(e.field(), "disparity.disparities") << bad.dump();
    }
    EXPECT_EQ(o.disparities, 64) << "the default must survive a refused value";
  }
}

TEST(ParamReader, TakesGivenValues) {
  Options o;
  const auto resolved = read({{"disparities", 32}, {"margin", 2}}, o);
  EXPECT_EQ(o.disparities, 32);
  EXPECT_DOUBLE_EQ(o.margin, 2.0);
  EXPECT_EQ(resolved["disparities"], 32);
}

TEST(ParamReader, RejectsUnknownKeyNamingIt) {
  Options o;
  try {
    (void)read({{"disparties", 32}}, o);
    FAIL();
  } catch (const ParamError& e) {
    EXPECT_EQ(e.field(), "disparity.disparties");
  }
}

TEST(ParamReader, RejectsWrongTypesAndRanges) {
  Options o;
  EXPECT_THROW((void)read({{"disparities", 2.7}}, o), ParamError);
  EXPECT_THROW((void)read({{"disparities", "64"}}, o), ParamError);
  EXPECT_THROW((void)read({{"fill", 1}}, o), ParamError);
  EXPECT_THROW((void)read({{"disparities", 40}}, o), ParamError);
  EXPECT_THROW((void)read({{"mode", 3}}, o), ParamError);
  EXPECT_THROW((void)read(nlohmann::json::array({1}), o), ParamError);
}

}  // namespace
}  // namespace easel::pipeline
