#include "partition/shard.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"

namespace tnm {

TEST(Shard, SharesPartitionTheTiles) {
  std::vector<TileKey> all;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) all.push_back({c, r});
  std::set<TileKey> seen;
  for (int i = 1; i <= 5; ++i)
    for (const auto& t : select_shard(all, parse_shard(std::to_string(i) + "/5"))) EXPECT_TRUE(seen.insert(t).second);
  EXPECT_EQ(seen.size(), all.size());
}

TEST(Shard, BadSpecsAreConfigErrors) {
  for (const char* s : {"0/2", "3/2", "1/0", "x", "1/2/3", "1/2x"}) EXPECT_THROW(parse_shard(s), ConfigError) << s;
}

}  // namespace tnm
