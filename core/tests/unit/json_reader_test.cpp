#include "easel/core/json_reader.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

using easel::core::json_excerpt;
using easel::core::JsonError;
using easel::core::JsonLimits;
using easel::core::read_json;

std::string nested_arrays(int depth) {
  return std::string(static_cast<std::size_t>(depth), '[') +
         std::string(static_cast<std::size_t>(depth), ']');
}

std::string nested_objects(int depth) {
  std::string text;
  for (int i = 0; i < depth; ++i)
    text += "{\"a\":";
  text += "1";
  text += std::string(static_cast<std::size_t>(depth), '}');
  return text;
}

std::string error_of(std::string_view text, const JsonLimits& limits = {}) {
  try {
    (void)read_json(text, limits);
  } catch (const JsonError& e) {
    return e.what();
  }
  return "";
}

TEST(JsonReader, ReadsOrdinaryJson) {
  const auto j = read_json(R"({"trimap": {"erosions": 4, "names": ["a", "b"]}, "x": null})");
  EXPECT_EQ(j.at("trimap").at("erosions").get<int>(), 4);
  EXPECT_EQ(j.at("trimap").at("names").size(), 2U);
  EXPECT_TRUE(j.at("x").is_null());
  EXPECT_EQ(read_json("3.5").get<double>(), 3.5);
}

TEST(JsonReader, NestingUpToTheLimitIsReadAndOneDeeperIsRefused) {
  const JsonLimits limits{.max_bytes = 1 << 20, .max_depth = 8};
  EXPECT_NO_THROW((void)read_json(nested_arrays(8), limits));
  EXPECT_NO_THROW((void)read_json(nested_objects(8), limits));
  EXPECT_EQ(error_of(nested_arrays(9), limits), "nested deeper than 8 levels");
  EXPECT_EQ(error_of(nested_objects(9), limits), "nested deeper than 8 levels");
  // Mixed containers count together.
  EXPECT_EQ(error_of(R"([{"a":[{"b":[{"c":[{"d":[{}]}]}]}]}])", limits),
            "nested deeper than 8 levels");
}

TEST(JsonReader, AHundredThousandLevelsAreRefusedWithoutRecursing) {
  // The input that crashed the server: 120,000 levels in 240 KB. Refused at level 33 of the
  // default limit, long before anything could recurse over it.
  const std::string deep = nested_arrays(120000);
  EXPECT_EQ(error_of(deep), "nested deeper than 32 levels");
  EXPECT_EQ(error_of(nested_objects(120000)), "nested deeper than 32 levels");
}

TEST(JsonReader, DuplicateKeysAreRefusedAtAnyDepth) {
  EXPECT_EQ(error_of(R"({"a": 1, "a": 2})"), "the key \"a\" appears twice in one object");
  EXPECT_EQ(error_of(R"({"s": {"k": [{"x": 1, "y": 2, "x": 3}]}})"),
            "the key \"x\" appears twice in one object");
  // The same key in sibling or nested objects is fine.
  EXPECT_NO_THROW((void)read_json(R"({"a": {"a": 1}, "b": {"a": 2}, "c": [{"a": 1}, {"a": 2}]})"));
}

TEST(JsonReader, TextOverTheSizeLimitIsRefusedBeforeParsing) {
  const JsonLimits limits{.max_bytes = 10, .max_depth = 4};
  EXPECT_EQ(error_of("[1,2,3,4,5]", limits), "larger than 10 bytes (11)");
  EXPECT_NO_THROW((void)read_json("[1,2,3,44]", limits));
}

TEST(JsonReader, InvalidTextAndHugeNumbersAreRefusedWithTheParsersReason) {
  const std::string truncated = error_of(R"({"a": [1, 2)");
  EXPECT_NE(truncated.find("parse error"), std::string::npos) << truncated;
  EXPECT_EQ(truncated.find("[json.exception"), std::string::npos) << truncated;
  EXPECT_NE(error_of("1e3000").find("number overflow"), std::string::npos);
  EXPECT_NE(error_of("").find("parse error"), std::string::npos);
  EXPECT_THROW((void)read_json("[]", JsonLimits{.max_bytes = 0, .max_depth = 4}),
               std::invalid_argument);
  EXPECT_THROW((void)read_json("[]", JsonLimits{.max_bytes = 10, .max_depth = 0}),
               std::invalid_argument);
}

TEST(JsonExcerpt, ContainersAreShownByKindAndSizeAndLongStringsAreCut) {
  EXPECT_EQ(json_excerpt(nlohmann::json::parse(R"({"a":1,"b":2})")), "an object of 2 keys");
  EXPECT_EQ(json_excerpt(nlohmann::json::parse("[[1]]")), "an array of 1 value");
  EXPECT_EQ(json_excerpt(nlohmann::json(12.5)), "12.5");
  EXPECT_EQ(json_excerpt(nlohmann::json(true)), "true");
  EXPECT_EQ(json_excerpt(nlohmann::json("short")), "\"short\"");
  const std::string cut = json_excerpt(nlohmann::json(std::string(10000, 'x')), 20);
  EXPECT_EQ(cut, "\"" + std::string(20, 'x') + "...\"");
  // Invalid UTF-8 in a string does not throw.
  EXPECT_FALSE(json_excerpt(nlohmann::json(std::string("\xff\xfe"))).empty());
}

TEST(JsonExcerpt, AValueNestedDeeperThanAnyStackIsShownWithoutRecursing) {
  // Built iteratively (nlohmann's destructor is iterative too): dump() of this would overflow.
  nlohmann::json deep = nlohmann::json::array();
  for (int i = 0; i < 200000; ++i)
    deep = nlohmann::json::array({std::move(deep)});
  EXPECT_EQ(json_excerpt(deep), "an array of 1 value");
}

}  // namespace
