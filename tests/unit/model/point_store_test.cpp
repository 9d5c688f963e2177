#include "model/point_store.hpp"

#include <gtest/gtest.h>

#include <utility>
#include <vector>

namespace tnm {

TEST(PointStore, PermuteMovesPointsAndFlags) {
  PointStore s;
  s.add({0, 0, 1}, kPointTerrain);
  s.add({1, 0, 2}, kPointNetwork);
  s.add({2, 0, 3}, kPointNode);
  const std::vector<VertexId> perm{2, 0, 1};
  s.permute(perm);
  EXPECT_EQ(s[2].z, 1);
  EXPECT_EQ(s.flags(2), kPointTerrain);
  EXPECT_EQ(s[0].z, 2);
  EXPECT_EQ(s.flags(1), kPointNode);
  EXPECT_EQ(s.bounds(), (Box2{0, 0, 2, 0}));
}

TEST(PointStore, PermuteMovesEveryPointForRandomPermutations) {
  // Fixed points, cycles of every length, and a few thousand points.
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    const std::size_t n = 1 + (seed * 389u) % 5000;
    PointStore s;
    std::vector<VertexId> perm(n);
    std::uint64_t x = seed * 0x9E3779B97F4A7C15ull;
    for (std::size_t i = 0; i < n; ++i) {
      s.add({double(i), -double(i), double(i % 7)}, static_cast<std::uint8_t>(1u << (i % 5)));
      perm[i] = static_cast<VertexId>(i);
    }
    for (std::size_t i = n; i > 1; --i) {  // Fisher-Yates, xorshift
      x ^= x << 13;
      x ^= x >> 7;
      x ^= x << 17;
      if (x % 4 != 0) std::swap(perm[i - 1], perm[x % i]);  // some points stay where they are
    }
    const PointStore before = s;
    s.permute(perm);
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_EQ(s[perm[i]], before[static_cast<VertexId>(i)]) << "seed " << seed << " point " << i;
      ASSERT_EQ(s.flags(perm[i]), before.flags(static_cast<VertexId>(i)));
    }
  }
}

}  // namespace tnm
