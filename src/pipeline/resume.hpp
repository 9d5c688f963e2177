#pragma once
// Resume and incremental update (DESIGN.md section 6): what a store already holds for
// a tile, so that `tnm run --resume` rebuilds only what changed and still ends with
// exactly the store a fresh run would write.
//
// Every run writes, next to each tile file, its record tiles/C_R.json (atomically,
// right after the tile file): the file's entry {col, row, file, crc32, bytes,
// input_hash} and the tile's evaluations in this run, one per tile round (docs/
// tiling.md: a round rebuilds the tiles of borders whose keep-set a tile vetoed), each
// {input_hash, vetoes: [[border, point], ...]}. A tile is a pure function of its input
// hash, and so are its vetoes; the records let a resumed run replay the rounds:
//  - an evaluation whose hash matches the tile file's entry (file present, size and
//    CRC-32 equal) reuses the file;
//  - one whose hash matches an earlier evaluation only takes its vetoes (the file is
//    built at the end if that evaluation turns out to be the tile's last);
//  - anything else builds the tile.
// Before a build the record is rewritten without a file entry, and after the tile file
// with it, so a kill in between never leaves a record that vouches for another file.
// manifest.json's entries (the last finished run: final evaluations, no vetoes) back
// up missing records. A record is a hint; the checks decide, so a stale or foreign
// record costs a rebuild, never a wrong tile.
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "partition/tile_key.hpp"
#include "store/manifest.hpp"

namespace tnm {

// Border vetoes of one tile evaluation: (border name, point index in its border file).
using BorderVetoes = std::vector<std::pair<std::string, std::size_t>>;

struct TileEvaluation {
  std::string input_hash;
  BorderVetoes vetoes;
  friend bool operator==(const TileEvaluation&, const TileEvaluation&) = default;
};

struct TileRecord {
  ManifestTile entry;                  // the tile file as written (file "" = no data)
  std::vector<TileEvaluation> rounds;  // this run's evaluations of the tile, in round order
  // Hash64 of the file's bytes. The CRC-32 alone cannot tell two valid tiles of the
  // same size apart (every section ends with its own CRC, so the whole file's CRC
  // depends on the lengths only, store/README.md), so records compare this instead.
  std::string content_hash;
};

// The content hash of a tile file's bytes (TileRecord::content_hash).
std::string content_hash(const std::string& bytes);

nlohmann::json to_json(const TileRecord& r);
std::optional<TileRecord> tile_record_from_json(const nlohmann::json& j);

class ResumeState {
 public:
  // resume == false: nothing is known (every tile is built). Unreadable records are
  // ignored (logged at debug level).
  ResumeState(std::filesystem::path store, bool resume);

  // The file entry of the tile if its file holds the build for input_hash (its content
  // hash, or for a manifest entry its CRC-32, and size match); *hash = the file's
  // content hash.
  std::optional<ManifestTile> reusable(const TileKey& key, const std::string& input_hash,
                                       std::string* hash = nullptr) const;
  // The vetoes an earlier evaluation with this input hash produced, if one is known.
  std::optional<BorderVetoes> known_vetoes(const TileKey& key, const std::string& input_hash) const;

  // Writes tiles/C_R.json (atomically). Thread-safe (one file per tile); what was
  // loaded is not changed, so lookups during a run see the store as it was.
  void record(const TileKey& key, const TileRecord& r) const;
  // The record loaded for the tile (nullptr: none).
  const TileRecord* find(const TileKey& key) const;

 private:
  std::filesystem::path store_;
  std::map<TileKey, TileRecord> records_;
};

// The path of a tile's record: tiles/C_R.json.
std::filesystem::path tile_record_path(const std::filesystem::path& store, const TileKey& key);

// Removes the temporary files (*.tmp.<pid>) of processes that no longer run from the
// store and its tiles/, borders/ and qa/ directories: a killed run's leftovers, which
// no reader opens. Returns how many were removed.
std::size_t remove_stale_temporaries(const std::filesystem::path& store);

// Creates a store directory, with a clear RuntimeError when it cannot be (e.g. a path
// component is a regular file, or permissions).
void ensure_directory(const std::filesystem::path& dir);

}  // namespace tnm
