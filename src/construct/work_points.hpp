#pragma once
// The vertex index space construction works in ("pre ids"), before the final
// renumbering in to_model: [0, T) the terrain samples in input order, [T, T + N) the
// network vertices of NetworkParts, [T + N, ...) the Steiner vertices the CDT creates
// at constraint intersections, in constraint order. Dropped samples and network
// vertices that coincide with an earlier vertex keep flags == 0 and are not output.
#include <cstdint>
#include <vector>

#include "core/geometry.hpp"
#include "model/point_store.hpp"

namespace tnm {

// Fixed points (TerrainSamples::point_flags): a tile's border and corner points and
// locked points are never dropped by snap, lakes or duplicates.
constexpr std::uint8_t kFixedPointFlags = kPointBorder | kPointCorner | kPointLocked;

struct WorkPoints {
  std::vector<Vec3> xyz;
  std::vector<std::uint8_t> flags;  // PointFlag bits; 0 = not a triangulation vertex
  std::uint32_t first_network = 0;  // T
  std::uint32_t first_steiner = 0;  // T + N
  // The caller fixed points (TerrainSamples::point_flags given): points with
  // kFixedPointFlags also keep their z under networks, pin river profiles, and network
  // part ends on kPointBorder / kPointCorner points are border nodes. Without it the
  // only such points are the raster's corners, which are merely never dropped.
  bool caller_fixed = false;
};

}  // namespace tnm
