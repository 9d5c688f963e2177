// LakeIndex: even-odd per lake with islands, points on rings are not inside.
#include "construct/lake_index.hpp"

#include <gtest/gtest.h>

#include "support/synthetic.hpp"

namespace tnm {
namespace {

//  y
//  10 +----------------+        lake 0: outer square 0..10 with an island 4..6
//     |    +----+      |        lake 1: square 20..30 (separate)
//   6 |    | is |      |
//   4 |    +----+      |
//   0 +----------------+
//     0    4    6      10
std::vector<LakeRing> rings() {
  return {{{{0, 0}, {10, 0}, {10, 10}, {0, 10}}, 0},
          {{{4, 4}, {4, 6}, {6, 6}, {6, 4}}, 0},
          {{{20, 0}, {30, 0}, {30, 10}, {20, 10}}, 1}};
}

TEST(LakeIndex, EvenOddWithIslandAndSeparateLakes) {
  const LakeIndex idx(rings());
  EXPECT_EQ(idx.lake_at({1, 1}), 0u);
  EXPECT_EQ(idx.lake_at({5, 5}), kNone);     // on the island
  EXPECT_EQ(idx.lake_at({3, 5}), 0u);        // left of the island, same row
  EXPECT_EQ(idx.lake_at({25, 5}), 1u);
  EXPECT_EQ(idx.lake_at({15, 5}), kNone);    // between the lakes
  EXPECT_EQ(idx.lake_at({-1, 5}), kNone);
}

TEST(LakeIndex, BoundaryIsNotInside) {
  const LakeIndex idx(rings());
  for (Vec2 p : {Vec2{0, 5}, Vec2{10, 5}, Vec2{5, 0}, Vec2{5, 10}, Vec2{0, 0}, Vec2{10, 10}, Vec2{4, 5}, Vec2{5, 4},
                 Vec2{6, 6}, Vec2{20, 10}})
    EXPECT_EQ(idx.lake_at(p), kNone) << p.x << "," << p.y;
}

TEST(LakeIndex, MatchesBruteForceOnRandomPolygon) {
  // A star-shaped random polygon; compare with a plain crossing-number test.
  test::Rng rng(7);
  std::vector<Vec2> poly;
  const int n = 200;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n, r = rng.uniform(20, 50);
    poly.push_back({100 + r * std::cos(a), 100 + r * std::sin(a)});
  }
  const LakeIndex idx({{poly, 3}});
  auto brute = [&](Vec2 p) {
    bool in = false;
    for (int i = 0, j = n - 1; i < n; j = i++) {
      const Vec2 a = poly[i], b = poly[j];
      if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) in = !in;
    }
    return in;
  };
  int inside = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vec2 p{rng.uniform(40, 160), rng.uniform(40, 160)};
    const bool expect = brute(p);
    inside += expect;
    EXPECT_EQ(idx.lake_at(p), expect ? 3u : kNone) << p.x << "," << p.y;
  }
  EXPECT_GT(inside, 5000);
}

}  // namespace
}  // namespace tnm
