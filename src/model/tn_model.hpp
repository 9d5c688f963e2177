#pragma once
// TNModel: one tile's model: points, levels (0 coarsest .. N finest), networks and the
// relations between networks (bridges).
#include <string>
#include <vector>

#include "model/curve_network.hpp"
#include "model/level.hpp"
#include "model/point_store.hpp"

namespace tnm {

// A crossing of an upper network (road, rail) over a lower one (river): one node in
// each network, both tied to the same terrain vertex. The terrain vertex carries the
// water z; the upper node keeps its deck z as own_z.
struct Bridge {
  std::uint32_t upper_network = kNone;
  NodeId upper_node = kNone;
  std::uint32_t lower_network = kNone;
  NodeId lower_node = kNone;
  VertexId vertex = kNone;
  double deck_z = 0;
  double water_z = 0;
  friend bool operator==(const Bridge&, const Bridge&) = default;
};

// Counts and findings of construction, kept in the tile for info/qa.
struct ConstructionReport {
  std::uint64_t samples_read = 0;       // terrain samples read (nodata excluded)
  std::uint64_t samples_nodata = 0;     // raster posts skipped as nodata
  std::uint64_t samples_snapped = 0;    // dropped: closer than `snap` to a network
  std::uint64_t samples_lake_set = 0;   // set to a lake level
  std::uint64_t samples_lake_dropped = 0;  // removed inside lakes (drop_interior)
  std::uint64_t samples_duplicate = 0;  // duplicate x,y dropped
  std::uint64_t river_violations = 0;   // uphill steps found along rivers
  std::uint64_t river_fixed = 0;        // vertices changed by the monotone fix
  double river_max_change = 0;          // largest height change of the fix (m)
  std::uint64_t crossings = 0;          // nodes created where links of two networks cross
  std::uint64_t junctions = 0;          // nodes created where links of one network meet
  std::vector<std::string> warnings;    // human-readable findings, in order
  friend bool operator==(const ConstructionReport&, const ConstructionReport&) = default;
};

// The raster post grid under a tile's finest mesh, from construction to decimation
// (not stored): vertex[r * cols + c] is the vertex at post (c, r), kNone where the post
// is nodata or was dropped. It lets the first level start from a bulk, certified
// coarsening of the plain grid (decimate/lattice_start.hpp). Empty for scattered points.
struct LatticeVertices {
  int cols = 0, rows = 0;
  std::vector<VertexId> vertex;
  bool empty() const { return cols <= 0 || rows <= 0; }
};

struct TNModel {
  std::string crs_wkt;                 // working CRS
  PointStore points;
  std::vector<CurveNetwork> networks;
  std::vector<Level> levels;           // levels[0] coarsest ... levels.back() finest
  std::vector<Bridge> bridges;
  ConstructionReport report;
  LatticeVertices lattice;  // transient, see LatticeVertices

  Level& finest() { return levels.back(); }
  const Level& finest() const { return levels.back(); }

  // Renumbers all vertex references (meshes, chains, nodes, bridges) and the points.
  void permute_vertices(std::span<const VertexId> new_of_old);
};

}  // namespace tnm
