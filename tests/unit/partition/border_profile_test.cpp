#include "partition/border_profile.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "support/synthetic.hpp"

namespace tnm {
namespace {

// Max vertical error of the finest profile against the kept vertices of `level`.
double profile_error(const std::vector<double>& s, const std::vector<double>& z, const std::vector<std::uint8_t>& m,
                     int level) {
  double e = 0;
  std::size_t a = 0;
  for (std::size_t b = 1; b < s.size(); ++b) {
    if (m[b] > level) continue;
    for (std::size_t i = a + 1; i < b; ++i) {
      const double t = (s[i] - s[a]) / (s[b] - s[a]);
      e = std::max(e, std::abs(z[i] - (z[a] + t * (z[b] - z[a]))));
    }
    a = b;
  }
  return e;
}

}  // namespace

TEST(BorderProfile, NestedWithinToleranceAndLockedKept) {
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    test::Rng rng(seed);
    const std::size_t n = 50 + seed * 17;
    std::vector<double> s(n), z(n);
    std::vector<std::uint8_t> locked(n, 0);
    double h = 100;
    for (std::size_t i = 0; i < n; ++i) {
      s[i] = i * 10.0 + rng.uniform(0, 5);
      h += rng.uniform(-3, 3);
      z[i] = h;
      locked[i] = rng.uniform() < 0.03;
    }
    locked[0] = locked[n - 1] = 1;
    const std::vector<double> tol{0.5, 2, 8, 32};
    const auto m = decimate_profile(s, z, locked, tol);
    const int N = static_cast<int>(tol.size());
    std::size_t prev_count = n + 1;
    for (int level = N; level >= 0; --level) {
      std::size_t count = 0;
      for (auto v : m) count += v <= level;
      EXPECT_LE(count, prev_count);  // nested: coarser levels keep fewer (a subset by construction)
      prev_count = count;
      const double eps = level == N ? 0 : tol[N - 1 - level];
      EXPECT_LE(profile_error(s, z, m, level), eps + 1e-9) << "seed " << seed << " level " << level;
    }
    for (std::size_t i = 0; i < n; ++i)
      if (locked[i]) {
        EXPECT_EQ(m[i], 0) << i;
      }
    EXPECT_EQ(decimate_profile(s, z, locked, tol), m);  // deterministic
  }
}

TEST(BorderProfile, StraightProfileKeepsOnlyLockedEnds) {
  std::vector<double> s{0, 1, 2, 3, 4}, z{0, 1, 2, 3, 4};
  std::vector<std::uint8_t> locked{1, 0, 0, 0, 1};
  const auto m = decimate_profile(s, z, locked, std::vector<double>{0.1});
  EXPECT_EQ(m, (std::vector<std::uint8_t>{0, 1, 1, 1, 0}));
}

}  // namespace tnm

namespace tnm {

// The first level's chords are capped (a tile cannot make them beside untouched rows of
// posts); coarser levels are not.
TEST(BorderProfile, FirstLevelChordsWithinTheCap) {
  std::vector<double> s(101), z(101, 5);
  std::vector<std::uint8_t> locked(101, 0);
  for (std::size_t i = 0; i < s.size(); ++i) s[i] = 10.0 * i;
  locked.front() = locked.back() = 1;
  const std::vector<double> tol{1, 4};
  const auto m = decimate_profile(s, z, locked, tol, 95.0);
  double last = 0, longest = 0;
  for (std::size_t i = 1; i < s.size(); ++i)
    if (m[i] <= 1) {  // kept by the first level (level 1 of 0..2)
      longest = std::max(longest, s[i] - last);
      last = s[i];
    }
  EXPECT_LE(longest, 95.0);
  EXPECT_GE(longest, 80.0);  // and no shorter than the cap needs
  std::size_t coarsest = 0;
  for (auto v : m) coarsest += v == 0;
  EXPECT_EQ(coarsest, 2u);  // flat: the coarsest level keeps the locked ends alone
}

}  // namespace tnm

namespace tnm {

// Samples beside the line: no first-level chord (over a removed vertex) passes over one
// closer than sliver times its length; coarser levels and chords over farther ones are
// free; no near samples is the plain profile.
TEST(BorderProfile, FirstLevelChordsAvoidSamplesBesideTheLine) {
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    test::Rng rng(seed);
    const std::size_t n = 200;
    std::vector<double> s(n), z(n);
    std::vector<std::uint8_t> locked(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      s[i] = i * 5.0 + rng.uniform(0, 2);
      z[i] = 100 + 0.01 * s[i] + rng.uniform(-0.2, 0.2);
    }
    locked.front() = locked.back() = 1;
    std::vector<NearSample> near;
    for (int k = 0; k < 30; ++k) near.push_back({rng.uniform(0, 1000), rng.uniform(0.001, 0.3)});
    std::sort(near.begin(), near.end(), [](const NearSample& a, const NearSample& b) { return a.s < b.s; });
    const double sliver = 2e-3;
    const std::vector<double> tol{1, 4};
    const auto plain = decimate_profile(s, z, locked, tol, 150.0);
    EXPECT_EQ(decimate_profile(s, z, locked, tol, 150.0, {}, sliver), plain);
    const auto m = decimate_profile(s, z, locked, tol, 150.0, near, sliver);
    EXPECT_LE(profile_error(s, z, m, 1), 1 + 1e-9);
    std::size_t a = 0, kept_plain = 0, kept = 0, blocked = 0;
    for (std::size_t b = 1; b < n; ++b) {
      kept_plain += plain[b] <= 1;
      if (m[b] > 1) continue;
      ++kept;
      for (const NearSample& w : near)
        if (b > a + 1 && s[a] < w.s && w.s < s[b]) {  // (a finest edge is no chord)
          EXPECT_GE(w.d, sliver * (s[b] - s[a])) << "seed " << seed;
        }
      a = b;
    }
    for (std::size_t b = 1, p = 0; b < n; ++b)
      if (plain[b] <= 1) {
        for (const NearSample& w : near)
          blocked += b > p + 1 && s[p] < w.s && w.s < s[b] && w.d < sliver * (s[b] - s[p]);
        p = b;
      }
    if (blocked > 0) {
      EXPECT_GT(kept, kept_plain) << "seed " << seed;  // it changed what it had to
    }
    std::size_t coarse = 0, coarse_plain = 0;
    for (std::size_t i = 0; i < n; ++i) {
      coarse += m[i] == 0;
      coarse_plain += plain[i] == 0;
    }
    EXPECT_LE(coarse, coarse_plain + 3) << "seed " << seed;  // coarser levels barely pay
  }
}

}  // namespace tnm
