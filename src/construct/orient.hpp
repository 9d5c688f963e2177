#pragma once
// Filtered exact orientation for the construct kernels: a double evaluation with
// Shewchuk's static error bound (ccwerrboundA), falling back to the exact predicate of
// model/predicates.hpp only when the sign is uncertain. Needs -ffp-contract=off (set
// for every tnm target): a contracted FMA invalidates the bound.
#include <cmath>
#include <span>

#include "core/geometry.hpp"
#include "model/predicates.hpp"

namespace tnm {

inline int orient2d_filtered(Vec2 a, Vec2 b, Vec2 c) {
  const double detl = (a.x - c.x) * (b.y - c.y);
  const double detr = (a.y - c.y) * (b.x - c.x);
  const double det = detl - detr;
  const double bound = 3.3306690738754716e-16 * (std::abs(detl) + std::abs(detr));
  if (det > bound) return 1;
  if (-det > bound) return -1;
  return orient2d(a, b, c);
}

// Whether the points span no triangle: fewer than 3 distinct positions, or all on one
// line (exact).
inline bool all_collinear(std::span<const Vec3> p) {
  std::size_t b = 1;
  while (b < p.size() && p[b].xy() == p[0].xy()) ++b;
  for (std::size_t c = b + 1; c < p.size(); ++c)
    if (orient2d_filtered(p[0].xy(), p[b].xy(), p[c].xy()) != 0) return false;
  return true;
}

}  // namespace tnm
