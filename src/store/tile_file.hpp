#pragma once
// The tile file (tiles/C_R.tnt): one tile's TNModel with all levels, versioned and
// checksummed per section, written atomically. Format: store/README.md.
#include <filesystem>
#include <string>

#include "model/tn_model.hpp"

namespace tnm {

inline constexpr std::uint32_t kTileFormatVersion = 1;

// Serializes the model to bytes (deterministic: the same model gives the same bytes).
std::string encode_tile(const TNModel& model);
// The same bytes, freeing the model's points and meshes as they are written (the model
// is left empty): a large tile and its encoding are not both whole in memory.
std::string encode_tile(TNModel&& model);
// Parses bytes; throws RuntimeError naming `what` (the file) on a bad magic, version,
// truncation or checksum mismatch.
TNModel decode_tile(const std::string& bytes, const std::string& what);

// Writes to "<path>.tmp.<pid>", fsyncs, renames over path. Throws RuntimeError on failure
// (leaving any previous file at path intact).
void write_file_atomic(const std::filesystem::path& path, const std::string& bytes);
std::string read_file(const std::filesystem::path& path);

void write_tile(const std::filesystem::path& path, const TNModel& model);
TNModel read_tile(const std::filesystem::path& path);

}  // namespace tnm
