#pragma once
// Lake interiors of one level: the level's triangles grouped into regions that meet
// across edges carrying no lake link (kEdgeLake); a region is a lake interior when each
// of its vertices is a lake vertex (kPointLake, or on a lake link of the level). Tile
// border and network vertices without the lake flag count neither way: a tile border
// cuts through lakes, and rivers run through them, without marking their vertices.
// Used by the flatness check and to fill lakes in renders.
#include <cstdint>
#include <vector>

#include "model/tn_model.hpp"

namespace tnm {

struct LakeRegions {
  std::vector<std::uint32_t> region;  // per triangle: its lake region, or kNone outside lakes
  std::uint32_t count = 0;
  std::vector<std::uint8_t> on_lake_link;  // per point: on a lake link of the level
};

LakeRegions find_lake_regions(const TNModel& m, std::size_t level);

}  // namespace tnm
