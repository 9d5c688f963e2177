#pragma once
// NetworkLines: one network's links at one level as polylines of points, the form the
// glTF writer draws them in. The points are the coordinates of the links' chain
// vertices, so every line runs exactly along edges of the level's surface.
#include <cstdint>
#include <string>
#include <vector>

#include "model/tn_model.hpp"

namespace tnm {

struct NetworkLines {
  std::string name;  // the network's name ("rivers")
  NetworkClass cls = NetworkClass::other;
  std::vector<Vec3> points;               // working CRS
  std::vector<std::uint32_t> offsets{0};  // polyline i is points[offsets[i], offsets[i+1])

  std::size_t num_polylines() const { return offsets.size() - 1; }
  std::size_t num_segments() const;  // sum over polylines of (points - 1)
  void add_polyline(std::span<const Vec3> polyline);
};

// The networks `selected` (indices into model.networks, as select_networks returns)
// at model.levels[level]: one NetworkLines per network, in `selected` order, one
// polyline per link. Throws ConfigError for a level the model lacks.
std::vector<NetworkLines> network_lines(const TNModel& model, std::size_t level,
                                        const std::vector<std::size_t>& selected);

// Appends the polylines of `more` to `into` (the same network of another tile).
void append_lines(NetworkLines& into, const NetworkLines& more);

}  // namespace tnm
