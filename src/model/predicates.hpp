#pragma once
// Exact geometric predicates (CGAL's filtered exact orientation). The only geometric
// decisions the model's checks make go through here.
#include "core/geometry.hpp"

namespace tnm {

// +1 if a, b, c turn counter-clockwise, -1 clockwise, 0 collinear; exact.
int orient2d(Vec2 a, Vec2 b, Vec2 c);

// Whether closed segments pq and rs intersect (touching counts); exact.
bool segments_intersect(Vec2 p, Vec2 q, Vec2 r, Vec2 s);

}  // namespace tnm
