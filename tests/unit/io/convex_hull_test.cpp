#include "io/convex_hull.hpp"

#include <gtest/gtest.h>

#include "model/predicates.hpp"
#include "support/synthetic.hpp"

namespace tnm::io_detail {
namespace {

TEST(ConvexHull, SquareWithInteriorAndCollinearPoints) {
  const std::vector<Vec3> pts{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 2, 0},
                              {1, 1, 0}, {0, 2, 0}, {0, 1, 0}, {2, 2, 5}};
  const auto h = convex_hull(pts);
  ASSERT_EQ(h.size(), 4u);
  EXPECT_EQ(h[0], (Vec2{0, 0}));
  EXPECT_EQ(h[1], (Vec2{2, 0}));
  EXPECT_EQ(h[2], (Vec2{2, 2}));
  EXPECT_EQ(h[3], (Vec2{0, 2}));
  EXPECT_DOUBLE_EQ(signed_area2(h), 8.0);
}

TEST(ConvexHull, DegenerateInputs) {
  EXPECT_TRUE(convex_hull(std::vector<Vec3>{}).empty());
  EXPECT_EQ(convex_hull(std::vector<Vec3>{{1, 1, 0}, {1, 1, 2}}).size(), 1u);
  EXPECT_EQ(convex_hull(std::vector<Vec3>{{0, 0, 0}, {1, 1, 0}, {3, 3, 0}, {2, 2, 0}}).size(), 2u);
}

TEST(ConvexHull, RandomPointsAreAllInsideAStrictlyConvexCcwHull) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    test::Rng rng(seed);
    std::vector<Vec3> pts;
    const int n = 10 + static_cast<int>(rng.next() % 2000);
    for (int i = 0; i < n; ++i) {
      // Snap to a coarse lattice half of the time to create collinear and duplicate points.
      double x = rng.uniform(-1e3, 1e3), y = rng.uniform(-1e3, 1e3);
      if (seed % 2) {
        x = std::round(x / 100) * 100;
        y = std::round(y / 100) * 100;
      }
      pts.push_back({596000 + x, 243000 + y, 0});
    }
    const auto h = convex_hull(pts);
    ASSERT_GE(h.size(), 3u);
    for (std::size_t i = 0; i < h.size(); ++i)  // strictly convex, CCW
      ASSERT_EQ(orient2d(h[i], h[(i + 1) % h.size()], h[(i + 2) % h.size()]), 1);
    for (const Vec3& p : pts)
      for (std::size_t i = 0; i < h.size(); ++i) ASSERT_GE(orient2d(h[i], h[(i + 1) % h.size()], p.xy()), 0);
  }
}

}  // namespace
}  // namespace tnm::io_detail
