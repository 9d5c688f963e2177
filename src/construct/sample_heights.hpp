#pragma once
// Terrain heights at arbitrary points: linear interpolation in the Delaunay
// triangulation of the samples (CGAL, exact predicates); outside the convex hull, the
// height of the nearest sample.
#include <span>
#include <vector>

#include "core/geometry.hpp"

namespace tnm {

// Queries are answered in order, each located from the previous one. When the queries
// are few compared with the samples (network vertices against a DEM), only the
// samples around them are triangulated, and each answer is certified: the triangle
// found (or the nearest-sample disk) has its circumscribed disk inside the gathered
// neighbourhood, so no other sample can change it and it is a triangle of the full
// Delaunay triangulation. Queries that cannot be certified (sparse data, the hull)
// are answered from the full triangulation. local = false forces the full one.
// Throws InputError if the samples do not span a triangle (fewer than 3 non-collinear).
std::vector<double> sample_heights(std::span<const Vec3> samples, std::span<const Vec2> queries,
                                   bool local = true);

}  // namespace tnm
