#pragma once
// Inputs and checks shared by the construct tests.
#include <string>
#include <vector>

#include "construct/build_finest_level.hpp"
#include "support/synthetic.hpp"

namespace tnm::test {

// A raster-like TerrainSamples from a grid: posts in grid order, post_index, the
// rectangle through the outer posts as domain.
TerrainSamples grid_terrain(const Grid& g);

// n scattered points in box with a smooth height field, no grid.
TerrainSamples scattered_terrain(const Box2& box, int n, std::uint32_t seed);

// A network of open (or closed) parts, one feature per part, fid = 1, 2, ...; one
// string field "name" with values "f<fid>".
NetworkData make_network(const std::string& name, NetworkClass cls, const std::vector<std::vector<Vec3>>& parts,
                         bool closed = false, ZSource z = ZSource::geometry);

// Rules with no snapping, no bridges, the given monotone rule.
RulesSection plain_rules(MonotoneRule monotone = MonotoneRule::off);

// check_mesh + check_links (and check_link_crossings when crossings is true) of the
// finest level; returns the problems found (first 10 joined).
std::string model_problems(const TNModel& m, bool crossings = true);

// Index of the model point with exactly this xy, or kNone.
std::uint32_t find_point(const TNModel& m, Vec2 p);

// Correctly rounded exact intersection of lines ab and cd (GMP/MPFR, independent of
// the implementation under test).
Vec2 exact_intersection_rounded(Vec2 a, Vec2 b, Vec2 c, Vec2 d);

}  // namespace tnm::test
