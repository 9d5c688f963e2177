#pragma once
// Filtered exact predicates for the decimation kernels. A floating-point evaluation with
// Shewchuk's static error bound ("Adaptive Precision Floating-Point Arithmetic and Fast
// Robust Geometric Predicates", 1997, stage A) decides almost every call inline; only
// near-degenerate inputs fall through to the exact predicates (model/predicates.hpp
// orient2d and CGAL's incircle in fast_predicates.cpp). The sign is always exact, given
// IEEE round-to-nearest without FMA contraction (-ffp-contract=off, pinned in CMake).
#include "core/geometry.hpp"
#include "model/predicates.hpp"

namespace tnm {

// Exact incircle fallback: +1 if d is inside the circle through the counter-clockwise
// a, b, c, -1 outside, 0 on it.
int incircle_exact(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

// +1 if a, b, c turn counter-clockwise, -1 clockwise, 0 collinear (exact).
inline int orient2d_filtered(const Vec3& a, const Vec3& b, const Vec3& c) {
  constexpr double kErrBound = (3.0 + 16.0 * 0x1p-53) * 0x1p-53;
  const double detleft = (a.x - c.x) * (b.y - c.y);
  const double detright = (a.y - c.y) * (b.x - c.x);
  const double det = detleft - detright;
  double detsum;
  if (detleft > 0) {
    if (detright <= 0) return det > 0 ? 1 : (det < 0 ? -1 : 0);
    detsum = detleft + detright;
  } else if (detleft < 0) {
    if (detright >= 0) return det > 0 ? 1 : (det < 0 ? -1 : 0);
    detsum = -detleft - detright;
  } else {
    return det > 0 ? 1 : (det < 0 ? -1 : 0);
  }
  const double bound = kErrBound * detsum;
  if (det >= bound || -det >= bound) return det > 0 ? 1 : -1;
  return orient2d(a.xy(), b.xy(), c.xy());
}

// orient2d(v, a, p) from the differences r = a - v and q = p - v, computed by the caller
// once per ray and once per point (it is Shewchuk's orient2d(a, p, v), term by term, so
// the same bound applies); the exact fallback needs the points themselves.
inline int orient2d_from(double rx, double ry, double qx, double qy, const Vec3& v, const Vec3& a,
                         const Vec3& p) {
  constexpr double kErrBound = (3.0 + 16.0 * 0x1p-53) * 0x1p-53;
  const double detleft = rx * qy;
  const double detright = ry * qx;
  const double det = detleft - detright;
  double detsum;
  if (detleft > 0) {
    if (detright <= 0) return det > 0 ? 1 : (det < 0 ? -1 : 0);
    detsum = detleft + detright;
  } else if (detleft < 0) {
    if (detright >= 0) return det > 0 ? 1 : (det < 0 ? -1 : 0);
    detsum = -detleft - detright;
  } else {
    return det > 0 ? 1 : (det < 0 ? -1 : 0);
  }
  const double bound = kErrBound * detsum;
  if (det >= bound || -det >= bound) return det > 0 ? 1 : -1;
  return orient2d(v.xy(), a.xy(), p.xy());
}

// Incircle with the same kind of filter (Shewchuk's iccerrboundA).
inline int incircle_filtered(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  constexpr double kErrBound = (10.0 + 96.0 * 0x1p-53) * 0x1p-53;
  const double adx = a.x - d.x, ady = a.y - d.y;
  const double bdx = b.x - d.x, bdy = b.y - d.y;
  const double cdx = c.x - d.x, cdy = c.y - d.y;
  const double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
  const double cdxady = cdx * ady, adxcdy = adx * cdy;
  const double adxbdy = adx * bdy, bdxady = bdx * ady;
  const double alift = adx * adx + ady * ady;
  const double blift = bdx * bdx + bdy * bdy;
  const double clift = cdx * cdx + cdy * cdy;
  const double det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) + clift * (adxbdy - bdxady);
  const double permanent = (std::abs(bdxcdy) + std::abs(cdxbdy)) * alift +
                           (std::abs(cdxady) + std::abs(adxcdy)) * blift +
                           (std::abs(adxbdy) + std::abs(bdxady)) * clift;
  const double bound = kErrBound * permanent;
  if (det > bound || -det > bound) return det > 0 ? 1 : -1;
  return incircle_exact(a, b, c, d);
}

}  // namespace tnm
