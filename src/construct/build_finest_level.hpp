#pragma once
// Construction of the finest level T_N of a tile (DESIGN.md section 3).
#include <string>
#include <vector>

#include "config/job_config.hpp"
#include "io/terrain_samples.hpp"
#include "io/vector_layer.hpp"
#include "model/tn_model.hpp"

namespace tnm {

class LakeLevels;  // construct/tile_support.hpp

// One network's input, already in the working CRS and clipped to the domain.
struct NetworkData {
  NetworkInput input;  // name, class, z rule
  VectorLayer layer;
};

// Builds T_N: terrain samples and every network vertex and link in one constrained
// Delaunay triangulation (CGAL, exact predicates, exact constraint intersections);
// crossings become nodes in both networks (bridges per rules.bridges); z resolved per
// rule; snap removal; lakes flat; rivers monotone (rules.rivers_monotone).
// The result has one level (the finest, tolerance 0) and a filled report.
// Throws InputError for data that cannot be triangulated (e.g. fewer than 3 samples).
TNModel build_finest_level(const TerrainSamples& terrain, const std::vector<NetworkData>& networks,
                           const RulesSection& rules, const std::string& crs_wkt);
// The same, taking over terrain.points' storage (left empty) instead of copying it.
// whole_lakes (a tiled job's tile): which terrain samples and network vertices lie in a
// lake's water is decided against the job's lakes whole, not against the lake rings the
// tile holds. A tile holds a lake cut into open pieces at its borders, or, inside a lake,
// only the rings of its islands: read as the lake, such a ring flooded its island.
// With whole_lakes the terrain samples other than fixed points (kFixedPointFlags) must
// come classified against the same lakes (kPointLake and the level set, or dropped with
// drop_interior), as a tile's tile_samples does; the fixed points are classified here.
TNModel build_finest_level(TerrainSamples&& terrain, const std::vector<NetworkData>& networks,
                           const RulesSection& rules, const std::string& crs_wkt,
                           const LakeLevels* whole_lakes = nullptr);

}  // namespace tnm
