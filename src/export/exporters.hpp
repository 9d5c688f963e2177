#pragma once
// Exports of one level of a store's tiles to files users open.
#include <filesystem>
#include <string>
#include <vector>

#include "model/tn_model.hpp"

namespace tnm {

struct ExportOptions {
  std::size_t level = 0;                 // index into TNModel::levels (0 = coarsest)
  std::vector<std::string> networks;     // empty = all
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

}  // namespace tnm
