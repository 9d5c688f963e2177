#include "export/merge_level.hpp"

#include <bit>

#include "core/error.hpp"
#include "export/network_selection.hpp"

namespace tnm {
namespace {

std::uint64_t mix(std::uint64_t h) {  // splitmix64 finalizer
  h ^= h >> 30;
  h *= 0xbf58476d1ce4e5b9ull;
  h ^= h >> 27;
  h *= 0x94d049bb133111ebull;
  return h ^ (h >> 31);
}

// Bit patterns, not values: the weld is exact equality of the stored doubles.
std::uint64_t hash_bits(const Vec3& v) {
  const std::uint64_t x = std::bit_cast<std::uint64_t>(v.x), y = std::bit_cast<std::uint64_t>(v.y),
                      z = std::bit_cast<std::uint64_t>(v.z);
  return mix(x ^ mix(y ^ mix(z)));
}

bool same_bits(const Vec3& a, const Vec3& b) {
  return std::bit_cast<std::uint64_t>(a.x) == std::bit_cast<std::uint64_t>(b.x) &&
         std::bit_cast<std::uint64_t>(a.y) == std::bit_cast<std::uint64_t>(b.y) &&
         std::bit_cast<std::uint64_t>(a.z) == std::bit_cast<std::uint64_t>(b.z);
}

}  // namespace

SurfaceWelder::SurfaceWelder(std::size_t level) : slots_(1024, kNone) { s_.level = static_cast<int>(level); }

void SurfaceWelder::grow() {
  // Re-inserting in vertex order reads the vertices sequentially (the old slots would
  // visit them at random). The vertices are distinct, so no comparisons are needed.
  slots_.assign(slots_.size() * 2, kNone);
  const std::size_t mask = slots_.size() - 1;
  for (std::uint32_t id = 0; id < s_.vertices.size(); ++id) {
    std::size_t at = hash_bits(s_.vertices[id]) & mask;
    while (slots_[at] != kNone) at = (at + 1) & mask;
    slots_[at] = id;
  }
}

std::uint32_t SurfaceWelder::find_or_add(const Vec3& v) {
  const std::size_t mask = slots_.size() - 1;
  std::size_t at = hash_bits(v) & mask;
  for (; slots_[at] != kNone; at = (at + 1) & mask)
    if (same_bits(s_.vertices[slots_[at]], v)) {
      ++welded_;
      return slots_[at];
    }
  if (s_.vertices.size() >= kNone - 1)
    throw RuntimeError("export: the merged level has more than " + std::to_string(kNone - 2) +
                       " vertices (PLY/OBJ indices are 32-bit)");
  const auto id = static_cast<std::uint32_t>(s_.vertices.size());
  s_.vertices.push_back(v);
  slots_[at] = id;
  if (2 * s_.vertices.size() > slots_.size()) grow();  // load factor <= 1/2
  return id;
}

void SurfaceWelder::add(const TNModel& tile, const std::string& name) {
  const std::size_t level = static_cast<std::size_t>(s_.level);
  if (level >= tile.levels.size())
    throw ConfigError(
        "export: tile " + name + ": level " + std::to_string(level) + " does not exist (the tile has " +
        std::to_string(tile.levels.size()) + " levels" +
        (tile.levels.empty() ? std::string() : ", 0.." + std::to_string(tile.levels.size() - 1)) + ")");
  if (tiles_ == 0) {
    first_name_ = name;
    crs_wkt_ = tile.crs_wkt;
  } else if (tile.crs_wkt != crs_wkt_) {
    throw RuntimeError("export: tile " + name + " has a different CRS than tile " + first_name_ +
                       " (a store's tiles share one working CRS)");
  }
  // As level_surface(tile, level), without its temporaries (the scratch array is reused
  // across tiles): mark the used vertices, weld them in point order, map the triangles.
  const Mesh& mesh = tile.levels[level].mesh;
  constexpr std::uint32_t kUsed = kNone - 1;  // merged ids stay below it (find_or_add)
  scratch_.assign(tile.points.size(), kNone);
  for (VertexId v : mesh.origins()) {
    if (v >= scratch_.size())
      throw RuntimeError("export: tile " + name + ": level " + std::to_string(level) + " uses vertex " +
                         std::to_string(v) + " but the tile has " + std::to_string(tile.points.size()) +
                         " points");
    scratch_[v] = kUsed;
  }
  for (VertexId v = 0; v < scratch_.size(); ++v)
    if (scratch_[v] == kUsed) scratch_[v] = find_or_add(tile.points[v]);
  // No exact reserve here: growing by the tile each time would copy the whole merged
  // array per tile; push_back's geometric growth keeps appends amortized O(1).
  for (TriangleId t = 0; t < mesh.num_triangles(); ++t)
    s_.triangles.push_back(
        {scratch_[mesh.vertex(t, 0)], scratch_[mesh.vertex(t, 1)], scratch_[mesh.vertex(t, 2)]});
  ++tiles_;
}

void SurfaceWelder::add(const LevelSurface& piece) {
  scratch_.resize(piece.vertices.size());
  for (std::size_t v = 0; v < piece.vertices.size(); ++v) scratch_[v] = find_or_add(piece.vertices[v]);
  for (const auto& t : piece.triangles) {
    for (std::uint32_t v : t)
      if (v >= piece.vertices.size())
        throw RuntimeError("export: a surface piece uses vertex " + std::to_string(v) + " of " +
                           std::to_string(piece.vertices.size()));
    s_.triangles.push_back({scratch_[t[0]], scratch_[t[1]], scratch_[t[2]]});
  }
  ++tiles_;
}

LevelSurface merge_level(const std::vector<const TNModel*>& tiles, std::size_t level) {
  return merge_level(tiles_from_models(tiles), level);
}

LevelSurface merge_level(const ExportTiles& tiles, std::size_t level) {
  ExportOptions opt;
  opt.level = level;
  return merge_level(tiles, opt);
}

LevelSurface merge_level(const ExportTiles& tiles, const ExportOptions& opt) {
  if (tiles.size() == 0) throw ConfigError("export: no tiles to merge");
  SurfaceWelder w(opt.level);
  tiles.for_each([&](std::size_t i, const TNModel& m) {
    select_networks(m, opt.networks);  // validates the names on every tile
    w.add(m, tiles.names[i]);
  });
  return w.take();
}

}  // namespace tnm
