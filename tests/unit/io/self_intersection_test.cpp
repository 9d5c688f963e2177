#include "io/self_intersection.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <iostream>

#include "model/predicates.hpp"
#include "support/synthetic.hpp"

namespace tnm::io_detail {
namespace {

std::vector<Vec3> pts(std::initializer_list<Vec2> l) {
  std::vector<Vec3> out;
  for (Vec2 p : l) out.push_back({p.x, p.y, 0});
  return out;
}

// O(n^2) reference: any non-adjacent pair that meets, or adjacent pair folding back.
bool brute_force(const std::vector<Vec3>& p, bool closed) {
  const std::size_t n = p.size(), m = closed ? n : n - 1;
  const auto a = [&](std::size_t i) { return p[i].xy(); };
  const auto b = [&](std::size_t i) { return p[(i + 1) % n].xy(); };
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = i + 1; j < m; ++j) {
      const bool adj = j == i + 1 || (closed && i == 0 && j == m - 1);
      if (!adj) {
        if (segments_intersect(a(i), b(i), a(j), b(j))) return true;
        continue;
      }
      Vec2 u, v, w;
      if (j == i + 1) {
        u = a(i);
        v = b(i);
        w = b(j);
      } else {
        u = b(0);
        v = a(0);
        w = a(m - 1);
      }
      if (orient2d(u, v, w) == 0 && (v.x - u.x) * (w.x - v.x) + (v.y - u.y) * (w.y - v.y) < 0) return true;
    }
  return false;
}

TEST(SelfIntersection, SimpleCases) {
  EXPECT_FALSE(find_self_intersection(pts({{0, 0}, {1, 0}, {1, 1}}), false));
  EXPECT_FALSE(find_self_intersection(pts({{0, 0}, {1, 0}, {1, 1}}), true));
  const auto x = find_self_intersection(pts({{0, 0}, {2, 2}, {2, 0}, {0, 2}}), false);
  ASSERT_TRUE(x);
  EXPECT_EQ(*x, (Vec2{1, 1}));
  // Bow-tie ring.
  EXPECT_TRUE(find_self_intersection(pts({{0, 0}, {2, 2}, {2, 0}, {0, 2}}), true));
  // Touching at a vertex (figure 6), a spike folding back, a closed 2-point ring.
  EXPECT_TRUE(find_self_intersection(pts({{0, 0}, {2, 0}, {2, 2}, {1, 0}}), false));
  const auto spike = find_self_intersection(pts({{0, 0}, {2, 0}, {1, 0}}), false);
  ASSERT_TRUE(spike);
  EXPECT_EQ(*spike, (Vec2{2, 0}));
  EXPECT_TRUE(find_self_intersection(pts({{0, 0}, {2, 0}}), true));
  // Collinear continuation is fine; a line ending on its own start is not.
  EXPECT_FALSE(find_self_intersection(pts({{0, 0}, {1, 0}, {2, 0}}), false));
  EXPECT_TRUE(find_self_intersection(pts({{0, 0}, {1, 0}, {1, 1}, {0, 0}}), false));
}

TEST(SelfIntersection, MatchesBruteForceOnRandomWalks) {
  int found = 0;
  for (std::uint32_t seed = 1; seed <= 200; ++seed) {
    const int n = 3 + static_cast<int>(seed * 7 % 300);
    auto line = test::random_polyline(Box2{0, 0, 1000, 1000}, n, seed);
    // Drop consecutive duplicates as the reader does.
    line.erase(
        std::unique(line.begin(), line.end(), [](const Vec3& a, const Vec3& b) { return a.xy() == b.xy(); }),
        line.end());
    if (line.size() < 3) continue;
    for (bool closed : {false, true}) {
      const bool expect = brute_force(line, closed);
      ASSERT_EQ(find_self_intersection(line, closed).has_value(), expect)
          << "seed " << seed << " closed " << closed;
      found += expect;
    }
  }
  EXPECT_GT(found, 10);  // the property was exercised on both outcomes
}

TEST(SelfIntersection, LongSimpleLineIsFast) {
  // A 20,000-vertex spiral: simple, so every candidate pair must be looked at.
  std::vector<Vec3> spiral;
  for (int i = 0; i < 20000; ++i) {
    const double t = i * 0.01, r = 10 + 5 * t;
    spiral.push_back({r * std::cos(t), r * std::sin(t), 0});
  }
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(find_self_intersection(spiral, false));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "[ time ] self-intersection test, 20,000-vertex spiral: " << s << " s\n";
  EXPECT_LT(s, 1.0);
  spiral.push_back({0, 0, 0});  // back through the middle: crosses every turn
  EXPECT_TRUE(find_self_intersection(spiral, false));
}

}  // namespace
}  // namespace tnm::io_detail
