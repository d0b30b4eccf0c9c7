#include "easel/core/json_fields.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>

namespace easel::core {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(JsonFields, UnknownFieldsAreNamedWithWhatIsExpected) {
  const auto j = nlohmann::json::parse(R"({"x": 1, "colour": 2})");
  EXPECT_NO_THROW(require_only_fields(j, {"x", "colour", "y"}, "stroke"));
  EXPECT_EQ(error_of([&] {
              require_only_fields(j, {"x", "y", "kind"}, "strokes[3]");
            }),
            "strokes[3]: unknown field 'colour' (expected x, y or kind)");
  EXPECT_EQ(error_of([&] { require_only_fields(nlohmann::json::array(), {"x"}, "scene"); }),
            "scene: expected an object (got an array of 0 values)");
  const nlohmann::json long_key = {{std::string(5000, 'k'), 1}};
  const auto message = error_of([&] { require_only_fields(long_key, {"x"}, "w"); });
  EXPECT_LT(message.size(), 100U) << "a long key is shortened, not echoed: " << message;
}

TEST(JsonFields, MissingAndMistypedFieldsAreNamed) {
  const auto j = nlohmann::json::parse(R"({"n": 3, "s": "a", "b": true, "d": 1.5, "neg": -1})");
  EXPECT_EQ(field<int>(j, "n", "w"), 3);
  EXPECT_EQ(field<std::string>(j, "s", "w"), "a");
  EXPECT_TRUE(field<bool>(j, "b", "w"));
  EXPECT_DOUBLE_EQ(field<double>(j, "n", "w"), 3.0) << "an integer is a number";
  EXPECT_EQ(error_of([&] { (void)field<int>(j, "m", "job"); }), "job: missing field 'm'");
  EXPECT_EQ(error_of([&] { (void)field<int>(j, "s", "job"); }),
            "job: field 's' must be an integer in [-2147483648, 2147483647] (got \"a\")");
  EXPECT_EQ(error_of([&] { (void)field<bool>(j, "n", "job"); }),
            "job: field 'n' must be true or false (got 3)");
  EXPECT_EQ(error_of([&] { (void)field<std::string>(j, "n", "job"); }),
            "job: field 'n' must be a string (got 3)");
  EXPECT_EQ(error_of([&] { (void)field<double>(j, "s", "job"); }),
            "job: field 's' must be a number (got \"a\")");
}

TEST(JsonFields, IntegersOutOfTheirTypesRangeAreRefusedNotWrapped) {
  const auto j = nlohmann::json::parse(
      R"({"big": 4294967296, "huge": 1e300, "neg": -1, "frac": 2.5, "max": 255})");
  EXPECT_NE(error_of([&] { (void)field<int>(j, "big", "w"); }).find("must be an integer"),
            std::string::npos)
      << "2^32 as int would wrap to 0";
  EXPECT_NE(error_of([&] { (void)field<int>(j, "huge", "w"); }).find("must be an integer"),
            std::string::npos);
  EXPECT_NE(error_of([&] { (void)field<std::uint32_t>(j, "neg", "w"); }).find("[0, 4294967295]"),
            std::string::npos);
  EXPECT_NE(error_of([&] { (void)field<int>(j, "frac", "w"); }).find("must be an integer"),
            std::string::npos);
  EXPECT_EQ(field<std::uint8_t>(j, "max", "w"), 255);
  EXPECT_EQ(field<std::int64_t>(j, "big", "w"), 4294967296LL);
}

TEST(JsonFields, OtherTypesGoThroughTheConversionAndAWrongTypeIsNamed) {
  const auto j = nlohmann::json::parse(R"({"v": [1, 2, 3], "s": "x"})");
  EXPECT_EQ((field<std::vector<int>>(j, "v", "w")), (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(error_of([&] { (void)field<std::vector<int>>(j, "s", "w"); }),
            "w: field 's' has the wrong type (got \"x\")");
}

}  // namespace
}  // namespace easel::core
