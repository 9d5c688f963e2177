#pragma once
// Terrain heights at arbitrary points: linear interpolation in the Delaunay
// triangulation of the samples (CGAL, exact predicates); outside the convex hull, the
// height of the nearest sample. Queries are answered in order, each located from the
// previous one, so points along a polyline cost O(1) each.
#include <span>
#include <vector>

#include "core/geometry.hpp"

namespace tnm {

// Throws InputError if the samples do not span a triangle (fewer than 3 non-collinear).
std::vector<double> sample_heights(std::span<const Vec3> samples, std::span<const Vec2> queries);

}  // namespace tnm
