#pragma once
// --shard I/N: a deterministic share of the tiles for one process of a distributed run
// (Slurm array, Kubernetes indexed job). Tile i (canonical order) goes to shard i mod N.
#include <string>
#include <vector>

#include "partition/tile_key.hpp"

namespace tnm {

struct ShardSpec {
  int index = 1;  // 1-based, as users write it ("1/4")
  int count = 1;
};

// Parses "I/N" with 1 <= I <= N; throws ConfigError naming --shard otherwise.
ShardSpec parse_shard(const std::string& s);

// The tiles of `all` (canonical order) that belong to the shard.
std::vector<TileKey> select_shard(const std::vector<TileKey>& all, const ShardSpec& shard);

}  // namespace tnm
