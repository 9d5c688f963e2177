#pragma once
// Orientation helpers for the construct kernels (orient2d_filtered is model/predicates.hpp's).
#include <cmath>
#include <span>

#include "core/geometry.hpp"
#include "model/predicates.hpp"

namespace tnm {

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
