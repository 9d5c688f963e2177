#pragma once
// manifest.json of a store: what the job was, its levels and tiles, checksums and
// per-level statistics. Replaced atomically.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tnm {

// Version of the manifest.json layout; read_manifest refuses a newer one.
inline constexpr int kManifestFormatVersion = 1;

struct ManifestLevel {
  int level = 0;              // 0 = coarsest
  double tolerance = 0;       // certified ε_k (m)
  double horizontal = 0;      // δ_k (m)
  std::uint64_t vertices = 0, triangles = 0, link_vertices = 0;
  double max_error = 0;       // measured max vertical error (m)
  double rmse = 0;
};

struct ManifestTile {
  int col = 0, row = 0;
  std::string file;           // relative to the store ("tiles/0_0.tnt")
  std::uint32_t crc32 = 0;    // of the whole file
  std::uint64_t bytes = 0;
  std::string input_hash;     // hash of the inputs and config the tile was built from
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
  std::vector<std::string> networks;      // network names in store order
  nlohmann::json summary;                 // counts: samples, nodes, links, bridges, ...
};

// Keys are written sorted (nlohmann::json objects are ordered maps), so the same
// manifest always gives the same text.
nlohmann::json to_json(const Manifest& m);
// Throws RuntimeError naming `what` and every missing key (or the key of the wrong type).
Manifest manifest_from_json(const nlohmann::json& j, const std::string& what);
// Writes <store>/manifest.json atomically, pretty-printed.
void write_manifest(const std::filesystem::path& store, const Manifest& m);
// Throws RuntimeError if the store has no readable manifest.
Manifest read_manifest(const std::filesystem::path& store);

}  // namespace tnm
