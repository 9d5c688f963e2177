#pragma once
// Filtered exact orientation for the construct kernels: a double evaluation with
// Shewchuk's static error bound (ccwerrboundA), falling back to the exact predicate of
// model/predicates.hpp only when the sign is uncertain. Needs -ffp-contract=off (set
// for every tnm target): a contracted FMA invalidates the bound.
#include <cmath>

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

}  // namespace tnm
