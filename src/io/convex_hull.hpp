#pragma once
// Convex hull of scattered points (Andrew's monotone chain, A. M. Andrew 1979).
// Guarantee: with the exact orient2d of model/predicates.hpp the result is the exact
// hull of the input doubles: counterclockwise, no repeated closing point, no three
// consecutive vertices collinear. Fewer than 3 vertices means the points span no area.
#include <span>
#include <vector>

#include "core/geometry.hpp"

namespace tnm::io_detail {

std::vector<Vec2> convex_hull(std::span<const Vec3> points);

// Twice the signed area of a closed outline (positive for counterclockwise).
double signed_area2(std::span<const Vec2> ring);

}  // namespace tnm::io_detail
