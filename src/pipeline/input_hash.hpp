#pragma once
// Input fingerprints of tiles and borders (DESIGN.md section 6, resume and update).
// A tile is a pure function of what these hashes cover, so an unchanged hash means an
// unchanged tile file:
//  - the tnm version and the tile and border format versions;
//  - the configuration sections that shape a tile: crs, terrain, networks, tiling,
//    levels and rules (not job: name, output, threads, memory_limit; not outputs; no
//    command-line option such as --threads or --progress changes a tile);
//  - the working CRS and the tile's key and rectangle;
//  - the terrain samples the tile took from its window (after lake flattening);
//  - its network pieces after the global network pre-pass (final coordinates and z,
//    so an edit that changes heights in a neighbouring tile through the pre-pass is
//    seen there);
//  - the border data it imposes: each border's input hash, points, flags and keep-set.
// A border's hash covers the versions, the configuration, its key and segment, the
// strip samples it read (after lake flattening), the network points on it and its two
// corner vertices. Hash64 is FNV-1a, 64 bits: a change detector, not a security hash.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "config/job_config.hpp"
#include "construct/build_finest_level.hpp"
#include "core/checksum.hpp"
#include "io/terrain_samples.hpp"
#include "store/border_file.hpp"

namespace tnm {

// The version written into manifests and input hashes: bump it when an algorithm
// change makes tiles or borders differ for the same inputs, so --resume rebuilds.
inline constexpr const char* kTnmVersion = "0.3.0";

// Hash (hex) of the configuration sections that shape tiles and borders.
std::string tile_config_hash(const JobConfig& cfg);

// A hash started with the versions, `kind` ("tile", "border") and the config hash.
Hash64 start_input_hash(const char* kind, const std::string& config_hash, const std::string& wkt);

void hash_points(Hash64& h, std::span<const Vec3> points);
void hash_bytes(Hash64& h, std::span<const std::uint8_t> bytes);
void hash_terrain(Hash64& h, const TerrainSamples& t);
void hash_networks(Hash64& h, const std::vector<NetworkData>& nets);
void hash_border(Hash64& h, const BorderData& b);

}  // namespace tnm
