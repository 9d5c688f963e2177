#pragma once
// Exact self-intersection test of a polyline or ring: does a segment meet a
// non-adjacent segment of the same chain, or fold back onto its neighbour?
// Candidate pairs come from a uniform bucket grid over the chain's bounding box
// (about one segment per cell), so typical lines cost O(n) instead of O(n^2); each
// candidate is decided by the exact segments_intersect / orient2d of
// model/predicates.hpp. The reported pair is the first in (i, j) order, so the result
// does not depend on the grid.
#include <optional>
#include <span>

#include "core/geometry.hpp"

namespace tnm::io_detail {

// points: consecutive points distinct in x,y. closed: the last point connects back
// to the first (which is not repeated). Returns a point where the chain meets itself.
std::optional<Vec2> find_self_intersection(std::span<const Vec3> points, bool closed);

}  // namespace tnm::io_detail
