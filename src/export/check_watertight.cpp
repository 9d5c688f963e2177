#include "export/check_watertight.hpp"

#include <algorithm>

#include "core/error.hpp"
#include "core/ids.hpp"

namespace tnm {

// Each triangle edge u->v is filed under min(u, v) as max(u, v) with the top bit set
// when it runs max -> min; sorting each vertex's short list groups the uses of every
// undirected edge. This needs 4 bytes per half-edge, not a hash map of edge pairs.
WatertightReport check_watertight(const LevelSurface& s) {
  constexpr std::uint32_t kBackward = 1u << 31;
  const std::size_t nv = s.vertices.size();
  if (nv >= kBackward)
    throw RuntimeError("check_watertight: " + std::to_string(nv) + " vertices (at most 2^31 - 1 supported)");
  if (3 * s.triangles.size() >= kNone)
    throw RuntimeError("check_watertight: " + std::to_string(s.triangles.size()) +
                       " triangles (at most (2^32 - 2) / 3 supported)");
  WatertightReport rep;
  const auto valid = [&](const std::array<std::uint32_t, 3>& t) {
    for (std::uint32_t v : t)
      if (v >= nv)
        throw RuntimeError("check_watertight: triangle vertex " + std::to_string(v) + " out of range (" +
                           std::to_string(nv) + " vertices)");
    return t[0] != t[1] && t[1] != t[2] && t[0] != t[2];
  };
  std::vector<std::uint32_t> offsets(nv + 1, 0);
  for (const auto& t : s.triangles) {
    if (!valid(t)) {
      ++rep.degenerate_triangles;
      continue;
    }
    for (int i = 0; i < 3; ++i) ++offsets[std::min(t[i], t[(i + 1) % 3]) + 1];
  }
  for (std::size_t v = 0; v < nv; ++v) offsets[v + 1] += offsets[v];
  std::vector<std::uint32_t> entries(offsets[nv]);
  std::vector<std::uint32_t> fill(offsets.begin(), offsets.end() - 1);
  for (const auto& t : s.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t a = t[i], b = t[(i + 1) % 3];
      entries[fill[std::min(a, b)]++] = a < b ? b : (a | kBackward);
    }
  }
  for (std::uint32_t v = 0; v < nv; ++v) {
    const auto first = entries.begin() + offsets[v], last = entries.begin() + offsets[v + 1];
    // Orders by the other vertex first, then forward before backward.
    std::sort(first, last, [](std::uint32_t x, std::uint32_t y) {
      return (x & ~kBackward) != (y & ~kBackward) ? (x & ~kBackward) < (y & ~kBackward) : x < y;
    });
    for (auto it = first; it != last;) {
      const std::uint32_t other = *it & ~kBackward;
      std::size_t forward = 0, backward = 0;
      for (; it != last && (*it & ~kBackward) == other; ++it) (*it & kBackward ? backward : forward)++;
      const std::size_t uses = forward + backward;
      if (uses == 1) {
        ++rep.boundary_edges;
        const Vec2 a = s.vertices[v].xy(), b = s.vertices[other].xy();
        rep.boundary_segments.push_back(forward ? std::pair{a, b} : std::pair{b, a});
      } else if (uses == 2) {
        if (forward != 1) ++rep.misoriented_edges;
      } else {
        ++rep.non_manifold_edges;
      }
    }
  }
  return rep;
}

}  // namespace tnm
