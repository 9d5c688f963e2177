#pragma once
// Resume and incremental update (DESIGN.md section 6): which tiles of a store are
// still valid for their current inputs, and the progress records that make a killed
// run resumable.
//
// A tile is reused when its file is present, its size and CRC-32 match the record,
// and the record's input hash equals the hash of the tile's inputs now. Records come
// from manifest.json (the last finished run) and from STORE/progress/C_R.json, one per
// tile written atomically right after the tile file by the run that built it (a run
// killed before finalize leaves them; finalize removes them once manifest.json lists
// the tiles). A record is only a hint: the checks above decide, so a stale or foreign
// record costs a rebuild, never a wrong tile.
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "partition/tile_key.hpp"
#include "store/manifest.hpp"

namespace tnm {

class ResumeState {
 public:
  // resume == false: nothing is reused (every tile is rebuilt). Unreadable records are
  // ignored (logged at debug level).
  ResumeState(std::filesystem::path store, bool resume);

  // The record of the tile if it can be reused for input_hash. An entry with an empty
  // file is a tile without data (it has no file).
  std::optional<ManifestTile> reusable(const TileKey& key, const std::string& input_hash) const;

  // Writes STORE/progress/C_R.json for a tile just built (atomically).
  void record(const ManifestTile& entry) const;

  // Removes STORE/progress (after manifest.json has been written).
  void clear() const;

 private:
  std::filesystem::path store_;
  std::map<TileKey, ManifestTile> records_;
};

// Removes the temporary files (*.tmp.<pid>) of processes that no longer run from the
// store and its tiles/, borders/, progress/ and qa/ directories: a killed run's
// leftovers, which no reader opens. Returns how many were removed.
std::size_t remove_stale_temporaries(const std::filesystem::path& store);

// Creates a store directory, with a clear RuntimeError when it cannot be (e.g. a path
// component is a regular file, or permissions).
void ensure_directory(const std::filesystem::path& dir);

}  // namespace tnm
