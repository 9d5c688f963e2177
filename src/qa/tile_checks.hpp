#pragma once
// The per-tile checks of `tnm qa`: pure, single-threaded functions of one tile's model
// that add their figures and findings to a QaReport (so tiles are visited one at a
// time and only the report grows). run_qa (qa/run_qa.hpp) calls them in this order for
// every tile; tests call them on hand-built models.
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "model/tn_model.hpp"
#include "qa/qa_report.hpp"

namespace tnm {

// The rules of the job that decide what is a fault (from the store's config.yaml).
struct QaRules {
  std::string monotone = "fix";    // rules.rivers.monotone: off | report | fix
  std::string flow = "auto";       // rules.rivers.flow: auto | digitized
  std::vector<double> tolerances;  // levels.tolerances, fine to coarse (empty: target percent)
};

// Levels: per level the counts, the certificate, the vertical error of the level's
// surface at every point of the tile (the finest level's vertices are the samples the
// certificate covers, DESIGN.md s. 4: the survivors of construction plus the network
// vertices) with its histogram, and check_mesh. Findings: mesh_valid, max_error (one
// per tile and level, at the worst sample, with the count over the tolerance),
// samples_outside, certificate_raised.
void check_level_errors(const TNModel& m, const std::string& tile, const QaRules& rules, QaReport& r);

// Topology: per network and level the nodes and links present; links that are not
// paths of constrained edges between their nodes (link_edge_path); two links that cross
// or overlap without a node, geometrically or at a shared vertex they pass through
// (link_crossing); a link that crosses, overlaps or revisits itself
// (link_self_intersection). Segments are bucketed in a grid, so the cost is about
// linear in the link vertices of the tile.
void check_link_topology(const TNModel& m, const std::string& tile, QaReport& r);

// Hydrology: lakes flat (every lake link's vertices, and every lake interior region of
// the finest level, at one height; a lake's level equal in every tile), rivers not
// uphill downstream at any level (downstream: from the higher end with flow auto, the
// chain order with digitized), bridges (deck not below water, heights equal to the
// nodes' and the vertex's), road/rail nodes on river nodes without a bridge.
// `lakes` carries from tile to tile each lake's level and what the interior check of a
// tile border vertex waits for (finish_lake_checks, after the last tile).
struct LakeState {
  // (network, feature) -> (level, tile)
  std::map<std::pair<std::string, std::int64_t>, std::pair<double, std::string>> levels;
  // Tile border vertices of roads, rails and other networks (heights of their own across
  // a lake): a road lying along a border belongs to one of its tiles, and the other has
  // the vertex at the road's height without the road.
  std::set<std::pair<double, double>> own_height_on_borders;
  struct Pending {  // a border vertex of a lake interior off the level
    std::string tile;
    Vec3 at;
    double level;
    int finest;  // the level index
  };
  std::vector<Pending> border_off_level;
  // Every lake link's vertices at the finest level, per (network, feature): once every
  // tile is read they are the whole shores (a ring cut at tile borders is its pieces).
  // 16 bytes per shore vertex, for the whole store.
  std::map<std::pair<std::string, std::int64_t>, std::vector<std::vector<Vec2>>> shores;
  // One lake sample (not on a shore) of each interior region with one: the region must
  // lie in a lake's water, by the whole shores (an island read as the lake was flooded,
  // its posts flagged and at the level, and passed every other check).
  struct WaterSample {
    std::string tile;
    Vec2 at;
    int finest;
  };
  std::vector<WaterSample> water;
};
void check_hydrology(const TNModel& m, const std::string& tile, const QaRules& rules, LakeState& lakes,
                     QaReport& r);
// The border vertices of lake interiors off the level that no tile has on a road, rail
// or other network: lake_flat findings. The water samples outside every lake's water
// by the whole shores (even-odd per feature, features whose shores are closed rings):
// lake_water findings, one per tile.
void finish_lake_checks(const LakeState& lakes, QaReport& r);

// How the river check reads river network `network`'s links at `level`: per link, 1
// when against its chain order. With flow auto each river part of the tile (its links
// in order along it, rings aside) runs from its higher end to its lower end, as the
// construction orients it; digitized: chain order.
std::vector<std::uint8_t> river_links_reversed(const TNModel& m, std::uint32_t network, std::size_t level,
                                               const QaRules& rules);
// Per point: 1 at a fixed height the river fix pins (a lake level or a bridge's water).
std::vector<std::uint8_t> fixed_heights(const TNModel& m);

}  // namespace tnm
