#include "core/checksum.hpp"

#include <gtest/gtest.h>

namespace tnm {

TEST(Checksum, Crc32MatchesTheStandardCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(crc32(s, 9), 0xCBF43926u);
  EXPECT_EQ(crc32(s + 4, 5, crc32(s, 4)), 0xCBF43926u);  // incremental
}

TEST(Checksum, Hash64IsStableAndSensitive) {
  Hash64 a, b, c;
  a.add("terrain");
  b.add("terrain");
  c.add("terrian");
  EXPECT_EQ(a.value(), b.value());
  EXPECT_NE(a.value(), c.value());
  EXPECT_EQ(a.hex().size(), 16u);
}

}  // namespace tnm
