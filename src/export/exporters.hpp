#pragma once
// Exports of one level of a store's tiles (one model, or several tiles merged) to files
// users open.
#include <filesystem>
#include <string>
#include <vector>

#include "export/export_tiles.hpp"
#include "export/gltf_frame.hpp"
#include "model/tn_model.hpp"

namespace tnm {

struct ExportOptions {
  std::size_t level = 0;              // index into TNModel::levels (0 = coarsest)
  std::vector<std::string> networks;  // empty = all
  // glb / tiles3d on the globe: the store's heights are WGS84 ellipsoidal already
  // (else EGM96 orthometric, converted: export/gltf_frame.hpp).
  bool ellipsoidal_heights = false;
};

// All three throw ConfigError for a level the model lacks or a network name it does not
// have (listing the available ones), RuntimeError (naming `out`) when writing fails;
// the file appears under `out` only when complete (temporary name, then rename), and a
// failed export leaves any previous file at `out` unchanged.
//
// The mesh exports hold only the vertices the level uses, renumbered compactly in
// PointStore order (export/level_surface.hpp, which merged multi-tile exports reuse).

// PLY, binary little endian: vertex x y z (double), face vertex_indices (uint32 list).
void export_ply(const TNModel& model, const ExportOptions& opt, const std::filesystem::path& out);
// OBJ text: v x y z (%.17g), f a b c (1-based).
void export_obj(const TNModel& model, const ExportOptions& opt, const std::filesystem::path& out);
// GeoPackage (GDAL GPKG driver), every layer in model.crs_wkt:
// - "terrain": Polygon Z, one triangle per feature; level, triangle (mesh triangle id).
// - one LineString Z layer per selected network, named after it: link_id, from_node,
//   to_node, feature (64-bit), part, then the input attributes typed as in
//   CurveNetwork::fields (integer -> Integer64, real -> Real, string -> String; an
//   empty value is NULL; a name clashing with a fixed column gets a "_2" suffix). The
//   geometry is the link's chain at the level; an end at a node with its own z (a
//   bridge deck) takes that z.
// - "nodes": Point Z; network, node_id, kind, own_z (NULL unless set); z = own_z if set.
// - "bridges": Point Z at the bridge vertex and deck_z; upper_network, upper_node,
//   lower_network, lower_node, deck_z, water_z (bridges touching a selected network).
// A network name that clashes with these layers (ignoring case) is a ConfigError.
void export_gpkg(const TNModel& model, const ExportOptions& opt, const std::filesystem::path& out);

// Several tiles of one store (a level of a tiled job), visited one at a time so only
// one tile plus the merged output is in memory (tile files are read as visited):
// - PLY / OBJ: the level's surfaces merged into one mesh, vertices with bit-identical
//   x, y, z welded (export/merge_level.hpp); vertex and triangle order tile by tile.
// - GeoPackage: "terrain" from the merged surface (triangle = merged triangle index);
//   the network layers hold the links of every tile with a first column "tile"
//   (text, the tile's name "C_R") before link_id, from_node, to_node, feature, part and
//   the attributes; link and node ids are the tile's own (a (tile, link_id) pair is
//   unique). A link cut at a border is one feature per tile. "nodes" and "bridges"
//   get the same "tile" column; a node where a link crosses a border (kind "border")
//   appears once per tile, at identical coordinates, so joining the two pieces of a
//   cut link is a match on the node's position. Every tile must have the level, the
//   same CRS and the same networks (names, classes, fields) as the first one, else
//   ConfigError / RuntimeError naming the tile. An input field named "tile" is renamed.
// An empty tile list is a ConfigError. With one tile the PLY/OBJ output equals the
// single-model export's.
void export_ply(const ExportTiles& tiles, const ExportOptions& opt, const std::filesystem::path& out);
void export_obj(const ExportTiles& tiles, const ExportOptions& opt, const std::filesystem::path& out);
void export_gpkg(const ExportTiles& tiles, const ExportOptions& opt, const std::filesystem::path& out);

// Tile files (tiles/C_R.tnt; the tile's name is the file's stem), read one at a time.
void export_ply(const std::vector<std::filesystem::path>& tile_files, const ExportOptions& opt,
                const std::filesystem::path& out);
void export_obj(const std::vector<std::filesystem::path>& tile_files, const ExportOptions& opt,
                const std::filesystem::path& out);
void export_gpkg(const std::vector<std::filesystem::path>& tile_files, const ExportOptions& opt,
                 const std::filesystem::path& out);

// Tiles in memory, named by position ("0", "1", ...; use tiles_from_models with names
// for "C_R" tile columns in a GeoPackage).
void export_ply(const std::vector<const TNModel*>& tiles, const ExportOptions& opt,
                const std::filesystem::path& out);
void export_obj(const std::vector<const TNModel*>& tiles, const ExportOptions& opt,
                const std::filesystem::path& out);
void export_gpkg(const std::vector<const TNModel*>& tiles, const ExportOptions& opt,
                 const std::filesystem::path& out);

// glTF 2.0 binary (export/write_glb.hpp has the layout): the level's surface (merged
// over the tiles as the PLY export, watertight) and each selected network as LINES,
// positions float32 relative to a centre stored as the root node's translation.
// frame ecef: WGS84 ECEF (export/gltf_frame.hpp; the store's CRS must be
// transformable to geographic coordinates, else InputError); local: the working CRS.
// Errors as the other exports; written atomically.
void export_glb(const TNModel& model, const ExportOptions& opt, const std::filesystem::path& out,
                GltfFrame::Kind frame = GltfFrame::Kind::ecef);
void export_glb(const ExportTiles& tiles, const ExportOptions& opt, const std::filesystem::path& out,
                GltfFrame::Kind frame = GltfFrame::Kind::ecef);
void export_glb(const std::vector<std::filesystem::path>& tile_files, const ExportOptions& opt,
                const std::filesystem::path& out, GltfFrame::Kind frame = GltfFrame::Kind::ecef);
void export_glb(const std::vector<const TNModel*>& tiles, const ExportOptions& opt, const std::filesystem::path& out,
                GltfFrame::Kind frame = GltfFrame::Kind::ecef);

// 3D Tiles 1.1 tileset of every level of every tile (ECEF), in directory `dir`:
// dir/tileset.json and dir/content/L<k>/<tile>.glb (one glb per tile and level, as
// write_glb, networks as ExportOptions::networks; ExportOptions::level is unused).
// Tree: a root without content (geometricError = max(2 ε_0, its box's diagonal)),
// refine REPLACE, with one chain per tile: level 0 (the coarsest), its child level 1,
// ... down to the finest level, each with geometricError = level_errors[k] (the
// certified ε_k of the manifest; empty = the first tile's Level::tolerance) and an
// oriented box (ECEF, east/north/up axes at the tile) holding that level's and every
// finer level's vertices, so each tile's box contains its content and its children's.
// Streams tile by tile (one tile and one glb in memory). The tileset is built in
// "<dir>.tmp-<pid>" and swapped into `dir`; an existing `dir` is replaced only when it
// is empty or holds a tileset.json, anything else is a ConfigError (export/output_dir.hpp).
// Every tile must have the same number of levels (level_errors.size() when given).
struct Tiles3dStats {
  std::size_t tiles = 0, levels = 0, contents = 0;  // contents = tiles * levels glb files
  std::uint64_t bytes = 0;                          // all glb files and tileset.json
};
Tiles3dStats export_tiles3d(const ExportTiles& tiles, const ExportOptions& opt, const std::vector<double>& level_errors,
                            const std::filesystem::path& dir);
Tiles3dStats export_tiles3d(const std::vector<std::filesystem::path>& tile_files, const ExportOptions& opt,
                            const std::vector<double>& level_errors, const std::filesystem::path& dir);

}  // namespace tnm
