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

// PLY, binary little endian: vertex x y z (double), face vertex_indices (uint32 list).
void export_ply(const TNModel& model, const ExportOptions& opt, const std::filesystem::path& out);
// OBJ text: v x y z, f a b c (1-based).
void export_obj(const TNModel& model, const ExportOptions& opt, const std::filesystem::path& out);
// GeoPackage: layer "terrain" (Polygon Z triangles, field level), one LineString Z
// layer per network (link_id, from_node, to_node, feature, part, input attributes),
// layer "nodes" (Point Z: network, node_id, kind, own_z), layer "bridges".
// Written to a temporary file and renamed on success.
void export_gpkg(const TNModel& model, const ExportOptions& opt, const std::filesystem::path& out);

}  // namespace tnm
