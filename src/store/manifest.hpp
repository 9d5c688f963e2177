#pragma once
// manifest.json of a store: what the job was, its levels and tiles, checksums and
// per-level statistics. Replaced atomically.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace tnm {

// Version of the manifest.json layout; read_manifest refuses a newer one.
inline constexpr int kManifestFormatVersion = 1;

// One level's figures. In a tiled store they are aggregated over the tiles:
// vertices, triangles and link_vertices are sums (a vertex on a border between two
// tiles is counted once in each tile), max_error is the maximum over the tiles.
struct ManifestLevel {
  int level = 0;          // 0 = coarsest
  double tolerance = 0;   // certified ε_k (m)
  double horizontal = 0;  // δ_k (m)
  std::uint64_t vertices = 0, triangles = 0, link_vertices = 0;
  double max_error = 0;  // measured max vertical error (m)
  double rmse = 0;
};

struct ManifestTile {
  int col = 0, row = 0;
  std::string file;         // relative to the store ("tiles/0_0.tnt")
  std::uint32_t crc32 = 0;  // of the whole file
  std::uint64_t bytes = 0;
  std::string input_hash;  // hash of the inputs and config the tile was built from
};

// The tiling scheme of a tiled store (partition/tiling_scheme.hpp TilingScheme, as
// plain numbers so the store does not depend on partition/): grid line c is
// x0 + c * size_x for c < cols and x_end for c == cols (y likewise).
struct ManifestTiling {
  double x0 = 0, y0 = 0;          // south-west corner of tile (0, 0), working CRS
  double size_x = 0, size_y = 0;  // tile edge along x and y (working CRS units, > 0)
  double x_end = 0, y_end = 0;    // east and north edge of the domain (the last lines)
  int cols = 1, rows = 1;         // tiles along x and y (>= 1)
  friend bool operator==(const ManifestTiling&, const ManifestTiling&) = default;
};

// One border file of a tiled store.
struct ManifestBorder {
  std::string name;         // BorderKey::name(): "V_1_0"
  std::string file;         // relative to the store ("borders/V_1_0.tnb")
  std::uint32_t crc32 = 0;  // of the whole file
  std::string input_hash;   // BorderData::input_hash
  friend bool operator==(const ManifestBorder&, const ManifestBorder&) = default;
};

struct Manifest {
  int format_version = 1;
  std::string tnm_version;
  std::string job_name;
  std::string crs_wkt;
  std::string crs_name;
  std::string config_hash;
  std::vector<ManifestLevel> levels;
  std::vector<ManifestTile> tiles;
  std::vector<std::string> networks;  // network names in store order
  nlohmann::json summary;             // counts: samples, nodes, links, bridges, ...
  // Optional (absent in single-tile stores written before tiling; read as defaults):
  std::optional<ManifestTiling> tiling;  // the scheme of a tiled store
  std::vector<ManifestBorder> borders;   // border files, in all_borders() order
};

// Keys are written sorted (nlohmann::json objects are ordered maps), so the same
// manifest always gives the same text. "tiling" is written only when set and
// "borders" only when not empty, so a single-tile manifest is unchanged.
nlohmann::json to_json(const Manifest& m);
// Throws RuntimeError naming `what` and every missing key (or the key of the wrong
// type), a tiling that is not a valid grid, a tile outside it, or a tile (col, row) or
// border name listed twice.
Manifest manifest_from_json(const nlohmann::json& j, const std::string& what);
// Writes <store>/manifest.json atomically, pretty-printed.
void write_manifest(const std::filesystem::path& store, const Manifest& m);
// Throws RuntimeError if the store has no readable manifest.
Manifest read_manifest(const std::filesystem::path& store);
// The same for a manifest under any file name (a shard's manifest.shard-I-of-N.json).
void write_manifest_file(const std::filesystem::path& file, const Manifest& m);
Manifest read_manifest_file(const std::filesystem::path& file);

}  // namespace tnm
