#pragma once
// ExportTiles: the tiles of a multi-tile export, handed to the exporter one at a time,
// so an export holds one tile plus the merged output, never the whole store.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "model/tn_model.hpp"

namespace tnm {

struct ExportTiles {
  // One name per tile, in export order: "C_R" (TileKey::name()). Error messages and
  // the GeoPackage "tile" columns use it.
  std::vector<std::string> names;
  // Calls fn with tile i's model. The model need live only during the call, so a
  // source that reads files keeps one tile in memory at a time.
  std::function<void(std::size_t i, const std::function<void(const TNModel&)>& fn)> visit;

  std::size_t size() const { return names.size(); }
};

// Tile files (tiles/C_R.tnt), each read with read_tile when visited; a tile's name is
// its file name without the extension ("3_4").
ExportTiles tiles_from_files(std::vector<std::filesystem::path> files);

// Models in memory (the pointers must outlive the ExportTiles). `names` gives one name
// per model; empty means "0", "1", ... (their positions).
ExportTiles tiles_from_models(std::vector<const TNModel*> models, std::vector<std::string> names = {});

}  // namespace tnm
