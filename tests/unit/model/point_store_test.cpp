#include "model/point_store.hpp"

#include <gtest/gtest.h>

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

}  // namespace tnm
