#pragma once
// LevelExtract: one level of a store (or of one model) as every writer consumes it: the
// merged surface and the selected networks' links, nodes and bridges, optionally cut
// to an area of interest (export/aoi.hpp) and reprojected (export/reproject.hpp).
//
//   tiles --extract_level--> LevelExtract --reproject (optional)--> write_ply / write_obj /
//                                                                   write_gpkg / write_landxml /
//                                                                   write_geotiff / write_geojson
//
// Tiles are visited one at a time (ExportTiles): each tile's surface is clipped on its
// own and welded into the merged surface on exact coordinates, and its links, nodes and
// bridges are appended, so memory holds one tile plus the extract.
//
// AOI rules (exact mode): triangles are clipped (export/clip_level.hpp); a link keeps its
// parts inside the AOI, cut exactly where its edges cross the AOI outline, at the same
// points as the clipped surface; a node or bridge is kept when its vertex lies in the
// closed AOI; each new link end gets a node of kind `aoi` (one per position per tile
// and network, ids after the tile's own nodes). whole_triangles: every triangle whose
// intersection with the AOI has positive area is kept unclipped; a link keeps its
// edges that are edges of a kept triangle (a cut link ends at the last vertex of a kept
// edge, with an `aoi` node there); a node or bridge is kept when a kept triangle uses
// its vertex.
#include <optional>
#include <string>
#include <vector>

#include "export/aoi.hpp"
#include "export/clip_level.hpp"
#include "export/export_tiles.hpp"
#include "export/level_surface.hpp"
#include "model/tn_model.hpp"

namespace tnm {

struct ExtractNode {
  std::uint32_t tile = 0;  // index into LevelExtract::tiles
  NodeId id = kNone;       // the tile's node id (aoi nodes: after the tile's own)
  NodeKind kind = NodeKind::end;
  bool has_position = false;  // false for a node without a vertex
  Vec3 position;              // the vertex: x, y and the terrain's z
  bool has_own_z = false;     // e.g. a bridge deck
  double own_z = 0;
  double z() const { return has_own_z ? own_z : position.z; }
};

struct ExtractLink {
  std::uint32_t tile = 0;
  LinkId id = kNone;  // the tile's link id; the parts of a link cut by the AOI share it
  NodeId from = kNone, to = kNone;
  std::int64_t feature = -1;
  std::uint32_t part = 0;
  std::vector<std::string> values;  // in ExtractNetwork::fields order
  // The chain at the level; an end at a node with its own z takes that z. Empty when
  // the chain has fewer than two vertices.
  std::vector<Vec3> points;
};

struct ExtractNetwork {
  std::string name;
  NetworkClass cls = NetworkClass::other;
  std::vector<Field> fields;
  std::vector<ExtractNode> nodes;  // tile by tile, by id
  std::vector<ExtractLink> links;  // tile by tile, by id (a cut link's parts in order)
};

struct ExtractBridge {
  std::uint32_t tile = 0;
  std::optional<std::string> upper_network, lower_network;  // names (none: bad index)
  NodeId upper_node = kNone, lower_node = kNone;
  bool has_position = false;
  Vec2 xy;  // the bridge vertex
  double deck_z = 0, water_z = 0;
};

struct LevelExtract {
  std::string crs_wkt;  // of every coordinate below
  std::size_t level = 0;
  double tolerance = 0;                  // certified ε of the level (max over the tiles)
  bool tiled = false;                    // from a store's tiles: writers add a "tile" column
  std::vector<std::string> tiles;        // tile names ("C_R"), indexed by the `tile` fields
  LevelSurface surface;                  // merged (welded on exact coordinates)
  std::vector<ExtractNetwork> networks;  // the selected networks, in model order
  std::vector<ExtractBridge> bridges;    // bridges touching a selected network
  std::size_t welded = 0;                // tile vertices that reused a merged one
};

struct ExtractOptions {
  std::size_t level = 0;
  std::vector<std::string> networks;  // empty: all
  const Aoi* aoi = nullptr;           // null: everything (no clipping at all)
  ClipMode mode = ClipMode::exact;
  bool surface = true;  // false: networks only (LevelExtract::surface stays empty)
};

// Throws as the multi-tile exporters do (exporters.hpp): ConfigError for a tile without
// the level or an unknown network name, RuntimeError for a tile whose CRS or networks
// (names, classes, fields) differ from the first tile's, or an empty tile list.
// Without an AOI the surface equals merge_level's.
LevelExtract extract_level(const ExportTiles& tiles, const ExtractOptions& opt);
// One model: tiled = false, tiles = {""}.
LevelExtract extract_level(const TNModel& model, const ExtractOptions& opt);

}  // namespace tnm
