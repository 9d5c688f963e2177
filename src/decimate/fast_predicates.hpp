#pragma once
// Filtered exact predicates for the decimation kernels. A floating-point evaluation with
// Shewchuk's static error bound ("Adaptive Precision Floating-Point Arithmetic and Fast
// Robust Geometric Predicates", 1997, stage A) decides almost every call inline; only
// near-degenerate inputs fall through to the exact predicates (orient2d_exact below,
// then model/predicates.hpp orient2d, and CGAL's incircle in fast_predicates.cpp). The sign is always exact,
// given IEEE round-to-nearest without FMA contraction (-ffp-contract=off, pinned in CMake).
#include <algorithm>
#include <cmath>

#include "core/geometry.hpp"
#include "model/predicates.hpp"

namespace tnm {

// Exact incircle fallback: +1 if d is inside the circle through the counter-clockwise
// a, b, c, -1 outside, 0 on it.
int incircle_exact(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

// The exact orientation where the static filter cannot decide: first by error-free
// transformations, then (rarely) CGAL. When the four coordinate differences are exact
// (nearby coordinates, Sterbenz) the determinant is p1 - p2 + e1 - e2 exactly, with the
// products rounded (p) and their exact errors (e, by fma); its sign is read off
// directly when p1 == p2 (then it is the sign of e1 - e2: a rounded difference keeps
// the sign and is 0 only for equal operands) or when |p1 - p2| is more than twice
// everything else. That settles collinear grid posts, the usual filter failure
// (millions per 1M-cell level), without exact arithmetic.
int orient2d_exact(const Vec3& a, const Vec3& b, const Vec3& c);

namespace predicates_detail {

// s = a - b and whether it is exact (Knuth's two-sum error is zero).
inline bool exact_difference(double a, double b, double* s) {
  *s = a - b;
  const double bb = *s - a;
  const double err = (a - (*s - bb)) + (-b - bb);
  return err == 0 && std::isfinite(*s);
}

// +1, -1 or 0: the sign of (ax-cx)(by-cy) - (ay-cy)(bx-cx); 2 when this stage cannot
// tell (inexact differences, tiny or huge products, or too close a call).
inline int orient2d_eft(const Vec3& a, const Vec3& b, const Vec3& c) {
  double adx, ady, bdx, bdy;
  if (!exact_difference(a.x, c.x, &adx) || !exact_difference(a.y, c.y, &ady) ||
      !exact_difference(b.x, c.x, &bdx) || !exact_difference(b.y, c.y, &bdy))
    return 2;
  const double p1 = adx * bdy, p2 = ady * bdx;
  // fma errors are exact unless a product underflows or overflows.
  constexpr double kTiny = 0x1p-900, kHuge = 0x1p900;
  for (const double p : {p1, p2})
    if (p != 0 && !(std::abs(p) > kTiny && std::abs(p) < kHuge)) return 2;
  const double e1 = std::fma(adx, bdy, -p1), e2 = std::fma(ady, bdx, -p2);
  if (p1 == p2) {
    const double e = e1 - e2;
    return e > 0 ? 1 : (e < 0 ? -1 : 0);
  }
  double s;
  if (!exact_difference(p1, p2, &s)) {
    // p1 - p2 = s + t exactly (two-sum); t is below half an ulp of s.
    const double bb = s - p1;
    const double t = (p1 - (s - bb)) + (-p2 - bb);
    if (std::abs(s) > 2 * (std::abs(t) + std::abs(e1) + std::abs(e2))) return s > 0 ? 1 : -1;
    return 2;
  }
  if (std::abs(s) > 2 * (std::abs(e1) + std::abs(e2))) return s > 0 ? 1 : -1;
  return 2;
}

}  // namespace predicates_detail

inline int orient2d_exact(const Vec3& a, const Vec3& b, const Vec3& c) {
  const int s = predicates_detail::orient2d_eft(a, b, c);
  return s != 2 ? s : orient2d(a.xy(), b.xy(), c.xy());
}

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
  return orient2d_exact(a, b, c);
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
  return orient2d_exact(v, a, p);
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

// Every triangle a collapse or flip creates must have 2 * area >= kMinShape * (longest
// edge)^2 (about a 0.06 degree smallest angle). Exact orientation alone admits
// triangles that are CCW by a rounding hair (grid posts at inexact spacings are "almost
// collinear"): a vertex then sits 1e-15 m from the opposite edge, the surface has a
// near-vertical wall there and no tolerance-based point location can measure it.
//
// A well-shaped triangle is also exactly counter-clockwise, so no orientation test is
// needed beside this one (it would fall back to exact arithmetic on collinear grid
// posts, the common case): the rounding error of twice_area (differences and products
// each rounded once) is below 1e-15 * 2 * l2, far below kMinShape * l2.
inline constexpr double kMinShape = 1e-3;

inline bool well_shaped(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double abx = b.x - a.x, aby = b.y - a.y, acx = c.x - a.x, acy = c.y - a.y;
  const double bcx = c.x - b.x, bcy = c.y - b.y;
  const double twice_area = abx * acy - acx * aby;
  const double l2 = std::max({abx * abx + aby * aby, acx * acx + acy * acy, bcx * bcx + bcy * bcy});
  return twice_area > 0 && twice_area >= kMinShape * l2;
}

// The plane of triangle (o, b, c) as slopes about o, and |z - plane(x, y)|.
struct Plane {
  double a, b;  // z = z_o + a (x - x_o) + b (y - y_o)
};

inline Plane plane_through(const Vec3& o, const Vec3& b, const Vec3& c) {
  const double d1x = b.x - o.x, d1y = b.y - o.y, d1z = b.z - o.z;
  const double d2x = c.x - o.x, d2y = c.y - o.y, d2z = c.z - o.z;
  const double det = d1x * d2y - d2x * d1y;
  return Plane{(d1z * d2y - d2z * d1y) / det, (d1x * d2z - d2x * d1z) / det};
}

inline double plane_error(const Vec3& o, const Plane& pl, double x, double y, double z) {
  return std::abs(z - (o.z + pl.a * (x - o.x) + pl.b * (y - o.y)));
}

}  // namespace tnm
