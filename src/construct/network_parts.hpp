#pragma once
// The network input flattened into parts over one vertex array, in the deterministic
// order every later step relies on: network, feature fid, part, position.
#include <cstdint>
#include <string>
#include <vector>

#include "construct/build_finest_level.hpp"
#include "core/geometry.hpp"

namespace tnm {

struct NetworkPart {
  std::uint32_t network = 0;  // index into the networks
  std::uint32_t feature = 0;  // index into layer.features
  std::uint32_t part = 0;     // index into feature.parts
  std::int64_t fid = -1;
  NetworkClass cls = NetworkClass::other;
  bool closed = false;
  bool clipped_start = false;
  bool clipped_end = false;
  std::uint32_t begin = 0, end = 0;  // vertex range in NetworkParts::xyz
};

struct NetworkParts {
  std::vector<NetworkPart> parts;
  std::vector<Vec3> xyz;              // z is NaN until resolved (network_heights)
  std::vector<std::uint8_t> sampled;  // 1 = z came from the terrain
  std::vector<std::uint8_t> lake;     // 1 = z is a lake level
  std::size_t size() const { return xyz.size(); }
};

// Flattens the parts. Consecutive exact duplicate points are dropped (and the closing
// duplicate of a ring); a part with fewer than 2 distinct points is skipped with a
// warning. Throws InputError for a non-finite x or y, naming network, layer and fid.
// keep_every_point: drop nothing, so vertex begin + i is point i of its part (for
// writing results back into the features); warnings are then never added.
NetworkParts gather_network_parts(const std::vector<NetworkData>& networks, std::vector<std::string>* warnings,
                                  bool keep_every_point = false);

}  // namespace tnm
