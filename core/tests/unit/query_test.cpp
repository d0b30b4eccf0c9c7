// The query parser against RFC 3986 (§2.1 percent-encoding, §3.4 query) and the WHATWG URL
// standard's examples of application/x-www-form-urlencoded splitting, minus '+' (RFC 3986 keeps
// it).

#include "easel/core/query.hpp"

#include <gtest/gtest.h>

namespace easel::core {
namespace {

TEST(Query, SplitsTheTargetAtTheFirstQuestionMark) {
  EXPECT_EQ(split_query("/v1/jobs?limit=5"),
            (std::pair<std::string_view, std::string_view>{"/v1/jobs", "limit=5"}));
  EXPECT_EQ(split_query("/v1/jobs").second, "");
  EXPECT_EQ(split_query("ur://h?studio=a?b").second, "studio=a?b") << "'?' may appear in a query";
}

TEST(Query, PercentDecodesKeysAndValuesAndKeepsPlus) {
  EXPECT_EQ(percent_decode("a%20b%2Fc%2fd"), "a b/c/d");
  EXPECT_EQ(percent_decode("1+1"), "1+1");
  EXPECT_EQ(percent_decode("%E2%82%AC"), "\xE2\x82\xAC") << "UTF-8 bytes of the euro sign";
  for (const char* bad : {"%", "%4", "%G0", "a%zz"})
    EXPECT_THROW((void)percent_decode(bad), QueryError) << bad;
}

TEST(Query, ItemsKeepTheirOrderRawTextAndFlags) {
  const auto items = parse_query("b=2&&a=%31&flag&c=");
  ASSERT_EQ(items.size(), 4U);
  EXPECT_EQ(items[0].key, "b");
  EXPECT_EQ(items[1].key, "a");
  EXPECT_EQ(items[1].value, "1");
  EXPECT_EQ(items[1].raw, "a=%31");
  EXPECT_FALSE(items[2].value.has_value());
  EXPECT_EQ(items[3].value, "");
  EXPECT_EQ(parse_query("x=a=b")[0].value, "a=b") << "split at the first '='";
  EXPECT_TRUE(parse_query("").empty());
  EXPECT_THROW((void)parse_query("=5"), QueryError);
}

TEST(Query, TheMapRefusesRepeatsAndMissingValuesByName) {
  EXPECT_EQ(parse_query_map("limit=5&state=running").at("state"), "running");
  try {
    (void)parse_query_map("limit=5&limit=6");
    FAIL();
  } catch (const QueryError& e) {
    EXPECT_STREQ(e.what(), "parameter 'limit' is given twice");
  }
  try {
    (void)parse_query_map("limit");
    FAIL();
  } catch (const QueryError& e) {
    EXPECT_STREQ(e.what(), "parameter 'limit' has no value");
  }
  const std::string long_key(5000, 'k');
  try {
    (void)parse_query_map(long_key);
    FAIL();
  } catch (const QueryError& e) {
    EXPECT_LT(std::string(e.what()).size(), 100U) << "a long key is cut";
  }
}

}  // namespace
}  // namespace easel::core
