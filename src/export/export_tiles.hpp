#pragma once
// ExportTiles: the tiles of a multi-tile export, handed to the exporter one at a time
// and in order, so an export holds the merged output plus at most one tile per thread
// (tiles read from files are read ahead in parallel), never the whole store.
#include <filesystem>
#include <functional>
#include <optional>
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
  // Optional: tile i's model, callable from any thread (file-backed tiles), so that
  // for_each reads tiles ahead on the other threads while fn works.
  std::function<TNModel(std::size_t i)> load;

  std::size_t size() const { return names.size(); }
  // fn(i, model) for every tile, in order, on the calling thread's turn. A tile that
  // cannot be read throws when its turn comes (the first bad tile in order, for any
  // thread count), after fn has seen every tile before it.
  void for_each(const std::function<void(std::size_t i, const TNModel&)>& fn) const;
};

// Tile files (tiles/C_R.tnt), each read with read_tile when visited; a tile's name is
// its file name without the extension ("3_4"). level: an export of that level only,
// whose tiles have only its mesh decoded (read_tile); nullopt: every level.
ExportTiles tiles_from_files(std::vector<std::filesystem::path> files,
                             std::optional<std::size_t> level = std::nullopt);

// Models in memory (the pointers must outlive the ExportTiles). `names` gives one name
// per model; empty means "0", "1", ... (their positions).
ExportTiles tiles_from_models(std::vector<const TNModel*> models, std::vector<std::string> names = {});

}  // namespace tnm
