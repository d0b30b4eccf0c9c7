// FNV-1a 64 against the test vectors published with the reference implementation (test_fnv.c in
// the FNV distribution at http://www.isthe.com/chongo/tech/comp/fnv/), not against our own output.

#include "easel/core/fingerprint.hpp"

#include <gtest/gtest.h>

namespace easel::core {
namespace {

TEST(Fingerprint, MatchesThePublishedFnv1a64Vectors) {
  EXPECT_EQ(fingerprint(""), "cbf29ce484222325");  // the offset basis itself
  EXPECT_EQ(fingerprint("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(fingerprint("b"), "af63df4c8601f1a5");
  EXPECT_EQ(fingerprint("foobar"), "85944171f73967e8");
  EXPECT_EQ(fnv1a64(""), kFnv1a64OffsetBasis);
}

TEST(Fingerprint, CoversEveryByteIncludingNulAndHighBytes) {
  const std::string a("ab\0c", 4);
  const std::string b("ab\0d", 4);
  EXPECT_NE(fingerprint(a), fingerprint(b));
  EXPECT_NE(fingerprint("\xff"), fingerprint("\x7f"));
  EXPECT_EQ(fingerprint(a).size(), 16U);
}

TEST(Fingerprint, ContinuingFromAStateEqualsHashingTheConcatenation) {
  EXPECT_EQ(fnv1a64("bar", fnv1a64("foo")), fnv1a64("foobar"));
  static_assert(fnv1a64("") == kFnv1a64OffsetBasis);
}

}  // namespace
}  // namespace easel::core
