#include "partition/shard.hpp"

#include <cstdio>

#include "core/error.hpp"

namespace tnm {

ShardSpec parse_shard(const std::string& s) {
  ShardSpec out;
  char tail = 0;
  if (std::sscanf(s.c_str(), "%d/%d%c", &out.index, &out.count, &tail) != 2 || out.count < 1 || out.index < 1 ||
      out.index > out.count)
    throw ConfigError("--shard: '" + s + "' is not a shard (expected I/N with 1 <= I <= N, e.g. 2/8)");
  return out;
}

std::vector<TileKey> select_shard(const std::vector<TileKey>& all, const ShardSpec& shard) {
  std::vector<TileKey> out;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (static_cast<int>(i % shard.count) == shard.index - 1) out.push_back(all[i]);
  return out;
}

}  // namespace tnm
