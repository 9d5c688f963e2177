#pragma once
// Terrain heights at arbitrary points: linear interpolation in the Delaunay
// triangulation of the samples (CGAL, exact predicates); outside the convex hull, the
// height of the nearest sample.
#include <cstdint>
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
//
// A triangle's height does not depend on which triangulation found it (its corners are
// taken in (x, y) order), so a certified answer is the same bit for bit whatever the
// samples beyond the disk are.
//
// Window mode (certified given): samples are every sample inside the closed box
// `window` of a larger set. (*certified)[k] = 1 when query k's answer is certified to
// be the larger set's whatever lies outside the window: a sample hit exactly, or a
// triangle whose disk lies strictly inside the window (and inside the gathered
// neighbourhood). A nearest-sample answer outside the hull is never certified (the
// larger set's hull may hold the query). Uncertified answers are the window's own, or
// NaN when the samples do not span a triangle; this mode does not throw for that.
std::vector<double> sample_heights(std::span<const Vec3> samples, std::span<const Vec2> queries,
                                   bool local = true, const Box2* window = nullptr,
                                   std::vector<std::uint8_t>* certified = nullptr);

}  // namespace tnm
