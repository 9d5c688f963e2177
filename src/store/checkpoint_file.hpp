#pragma once
// Checkpoint files (checkpoints/C_R.tnc): what a tile's first level left
// (LevelCheckpoint), so that a tile built again in a later border-veto round, or by
// `--finalize` after shards, skips its construction's most expensive step. A cache, not
// part of the store: deleted when the job ends, and trusted
// only through their key (build_levels compares it with a hash of the tile's inputs)
// and their checksums. Framed like the tile and border files (store/README.md).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "decimate/build_levels.hpp"

namespace tnm {

inline constexpr std::uint32_t kCheckpointFormatVersion = 2;

std::string encode_checkpoint(const LevelCheckpoint& c);
// Throws RuntimeError naming `what` on a bad magic, version, truncation or checksum.
LevelCheckpoint decode_checkpoint(const std::string& bytes, const std::string& what);

// write_file_atomic (a torn file would fail its checksums anyway).
void write_checkpoint(const std::filesystem::path& path, const LevelCheckpoint& c);
// The checkpoint at path, or nothing when it is missing or unreadable (logged at debug).
std::optional<LevelCheckpoint> read_checkpoint(const std::filesystem::path& path);

}  // namespace tnm
