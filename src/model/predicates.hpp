#pragma once
// Exact geometric predicates (CGAL's filtered exact orientation). The only geometric
// decisions the model's checks make go through here.
#include <cmath>

#include "core/geometry.hpp"

namespace tnm {

// +1 if a, b, c turn counter-clockwise, -1 clockwise, 0 collinear; exact.
int orient2d(Vec2 a, Vec2 b, Vec2 c);

// The same sign, from a double evaluation with Shewchuk's static error bound
// (ccwerrboundA), falling back to orient2d only when the sign is uncertain. Needs
// -ffp-contract=off (set for every tnm target): a contracted FMA invalidates the bound.
inline int orient2d_filtered(Vec2 a, Vec2 b, Vec2 c) {
  const double detl = (a.x - c.x) * (b.y - c.y);
  const double detr = (a.y - c.y) * (b.x - c.x);
  const double det = detl - detr;
  const double bound = 3.3306690738754716e-16 * (std::abs(detl) + std::abs(detr));
  if (det > bound) return 1;
  if (-det > bound) return -1;
  return orient2d(a, b, c);
}

// Whether closed segments pq and rs intersect (touching counts); exact.
bool segments_intersect(Vec2 p, Vec2 q, Vec2 r, Vec2 s);

}  // namespace tnm
