#include "partition/border_profile.hpp"

#include <gtest/gtest.h>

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
      if (locked[i]) EXPECT_EQ(m[i], 0) << i;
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
