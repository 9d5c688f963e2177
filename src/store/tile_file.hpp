#pragma once
// The tile file (tiles/C_R.tnt): one tile's TNModel with all levels, versioned and
// checksummed per section, written atomically. Format: store/README.md.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "model/tn_model.hpp"

namespace tnm {

inline constexpr std::uint32_t kTileFormatVersion = 4;

// What a tile's HEAD section says of it: its counts and each level's figures, enough to
// sum a store's figures (the manifest) without reading the rest of the file. The
// decoder checks it against the other sections.
struct TileLevelSummary {
  double tolerance = 0, horizontal = 0;
  double max_error = 0, rmse = 0;  // Level::max_error, Level::rmse
  std::uint64_t vertices = 0;      // points.level_sizes()[k]
  std::uint64_t triangles = 0;
  std::uint64_t link_vertices = 0;  // chain vertices over every network
};
struct TileSummary {
  std::uint64_t points = 0, networks = 0, bridges = 0;
  std::uint64_t nodes = 0, links = 0;    // over every network
  std::uint64_t samples_snapped = 0;     // report.samples_snapped
  std::vector<TileLevelSummary> levels;  // level 0 (coarsest) first
};
TileSummary summarize_tile(const TNModel& model);

// Serializes the model to bytes (deterministic: the same model gives the same bytes).
std::string encode_tile(const TNModel& model);
// The same bytes, freeing the model's points and meshes as they are written (the model
// is left empty): a large tile and its encoding are not both whole in memory.
std::string encode_tile(TNModel&& model);
// Parses bytes; throws RuntimeError naming `what` (the file) on a bad magic, version,
// truncation or checksum mismatch. only_level (an export of one level): the model ends
// at that level, as the file's sections up to its LEVL give it: the points of levels
// 0..only_level, those levels with their tolerances, errors and chains, and only that
// level's mesh unpacked (the coarser ones empty). Every section's checksum is checked
// either way.
TNModel decode_tile(const std::string& bytes, const std::string& what,
                    std::optional<std::size_t> only_level = std::nullopt);

// When a written file survives a crash of the machine (a killed process loses nothing
// either way: the bytes are in the page cache).
enum class Durability {
  now,       // the file and its directory entry are fsynced before the write returns
  deferred,  // not yet: the caller fsyncs it (sync_file, sync_directory) before a commit
             // point that relies on it (a store's manifest), or it is a cache
};

// Writes to "<path>.tmp.<pid>", fsyncs (Durability::now), renames over path. Throws
// RuntimeError on failure (leaving any previous file at path intact).
void write_file_atomic(const std::filesystem::path& path, const std::string& bytes,
                       Durability durability = Durability::now);
// The same for bytes made on the way: produce(out) calls out(chunk) for each piece, in
// order. An exception from produce also leaves path intact and no temporary file.
using FileOut = std::function<void(std::string_view)>;
void write_file_atomic(const std::filesystem::path& path, const std::function<void(const FileOut&)>& produce,
                       Durability durability = Durability::now);
// fsync of a file written with Durability::deferred (a missing file is skipped), and of a
// directory, so that the renames into it survive a crash (file systems that cannot fsync
// a directory are let be). Throw RuntimeError naming the path.
void sync_file(const std::filesystem::path& path);
void sync_directory(const std::filesystem::path& dir);
std::string read_file(const std::filesystem::path& path);

void write_tile(const std::filesystem::path& path, const TNModel& model);

// What the store records of a written tile file.
struct WrittenFile {
  std::uint32_t crc32 = 0;   // of the whole file (core/checksum.hpp crc32)
  std::uint64_t bytes = 0;
  std::string content_hash;  // Hash64 of the file as a string (length, then bytes), hex
};
// Writes encode_tile(std::move(model))'s bytes to path atomically without holding them:
// each section's size is measured first, then the section is streamed to the file in
// chunks while the model's points and meshes are freed. The model is left empty.
WrittenFile write_tile(const std::filesystem::path& path, TNModel&& model,
                       Durability durability = Durability::now);
// only_level: as decode_tile's, reading only the file's sections up to that level's LEVL
// (their checksums are checked, the rest of the file is not read): a coarse level's
// export reads a small part of a tile whose finest level is nearly all of it.
TNModel read_tile(const std::filesystem::path& path, std::optional<std::size_t> only_level = std::nullopt);
// The summary in a tile file's HEAD section, reading only that section (its CRC is
// checked, not the rest of the file: decode_tile checks everything). *file_size: the
// file's size.
TileSummary read_tile_summary(const std::filesystem::path& path, std::uint64_t* file_size = nullptr);

}  // namespace tnm
