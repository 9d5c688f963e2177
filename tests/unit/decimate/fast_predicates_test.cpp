#include "decimate/fast_predicates.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "model/predicates.hpp"

namespace tnm {
namespace {

struct Rng {
  std::uint64_t s;
  double uniform() {  // [0, 1)
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(s >> 11) * 0x1p-53;
  }
  int below(int n) { return static_cast<int>(uniform() * n); }
};

// Every way the filter, the error-free stage and CGAL could disagree: grid posts
// (exactly collinear triples, the error-free stage's case), grid posts nudged by an
// ulp (near-collinear), decimal spacings with inexact differences, UTM-sized and
// tiny coordinates, and plain random points. The sign must equal CGAL's every time.
TEST(FastPredicates, OrientationEqualsCgalOnDegenerateAndRandomInputs) {
  Rng rng{20261214};
  std::size_t eft_decided = 0;
  for (int i = 0; i < 200000; ++i) {
    const int kind = i % 5;
    const double x0 = kind == 3 ? 1e-3 : (rng.below(2) ? 500000.0 : 5000000.0);
    const double y0 = kind == 3 ? -2e-3 : 4000000.0 + 0.5;
    const double step = kind == 2 ? 0.1 : (kind == 3 ? 1e-6 : 10.0);
    Vec3 p[3];
    for (Vec3& q : p) {
      q = {x0 + step * rng.below(40), y0 + step * rng.below(40), 0};
      if (kind == 4) q = {x0 + 1000 * rng.uniform(), y0 + 1000 * rng.uniform(), 0};
    }
    if (kind == 1) {  // collinear, then one coordinate nudged by 0, 1 or 2 ulps
      p[2] = {2 * p[1].x - p[0].x, 2 * p[1].y - p[0].y, 0};
      for (int n = rng.below(3); n > 0; --n) p[2].y = std::nextafter(p[2].y, 1e300);
    }
    const int want = orient2d(p[0].xy(), p[1].xy(), p[2].xy());
    ASSERT_EQ(orient2d_filtered(p[0], p[1], p[2]), want) << "case " << i << " kind " << kind;
    ASSERT_EQ(orient2d_exact(p[0], p[1], p[2]), want) << "case " << i << " kind " << kind;
    const double rx = p[1].x - p[0].x, ry = p[1].y - p[0].y, qx = p[2].x - p[0].x, qy = p[2].y - p[0].y;
    ASSERT_EQ(orient2d_from(rx, ry, qx, qy, p[0], p[1], p[2]), want) << "case " << i << " kind " << kind;
    if (predicates_detail::orient2d_eft(p[0], p[1], p[2]) != 2) ++eft_decided;
  }
  // The error-free stage decides the grid cases (it would be no use otherwise).
  EXPECT_GT(eft_decided, 100000u);
}

}  // namespace
}  // namespace tnm
