#pragma once
// Synthetic tiles of one global grid, side by side along x, for the AOI clip tests:
// tile t covers global columns [t n, (t + 1) n] and rows [0, n] of a 10 m grid (n even).
// A post's x, y, z is a function of its global column and row only, so the posts of a
// shared border are bit-identical in both tiles (as a real tiling guarantees).
//
// Level 1 (finest): every post, each cell split along a diagonal chosen by a hash of
// the global cell. Level 0: the posts with even column and row (a grid of 20 m cells),
// so both tiles drop the same border posts. Points are stored level 0 first.
#include <cmath>
#include <cstdint>
#include <vector>

#include "model/tn_model.hpp"

namespace tnm::test {

inline constexpr double kGridX0 = 500000.125, kGridY0 = 5100000.375, kGridStep = 10.0;

inline std::uint64_t grid_hash(std::uint64_t a, std::uint64_t b) {
  std::uint64_t h = a * 0x9E3779B97F4A7C15ull ^ (b + 0x7F4A7C15ull) * 0xBF58476D1CE4E5B9ull;
  h ^= h >> 31;
  h *= 0x94D049BB133111EBull;
  return h ^ (h >> 29);
}

inline Vec3 grid_post(int gc, int gr) {
  const double noise = static_cast<double>(grid_hash(gc, gr) >> 11) * 0x1.0p-53;  // [0, 1)
  return {kGridX0 + kGridStep * gc, kGridY0 + kGridStep * gr,
          200.0 + 0.8 * gc - 0.3 * gr + 6.0 * std::sin(gc * 0.37) * std::cos(gr * 0.23) + 2.5 * noise};
}

// Tile `t` of n x n cells with two levels (see above).
inline TNModel grid_tile(int t, int n) {
  TNModel m;
  m.crs_wkt = "LOCAL_CS[\"grid tiles\"]";
  const int c0 = t * n;
  std::vector<VertexId> id((n + 1) * (n + 1));
  const auto local = [&](int c, int r) { return r * (n + 1) + c; };
  VertexId next = 0;
  for (int pass = 0; pass < 2; ++pass)
    for (int r = 0; r <= n; ++r)
      for (int c = 0; c <= n; ++c) {
        const bool coarse = c % 2 == 0 && r % 2 == 0;
        if (coarse != (pass == 0)) continue;
        id[local(c, r)] = next++;
        std::uint8_t f = kPointTerrain;
        if (c == 0 || c == n || r == 0 || r == n) f |= kPointBorder;
        m.points.add(grid_post(c0 + c, r), f);
      }
  const auto quad = [&](Mesh& mesh, int c, int r, int s) {
    const VertexId a = id[local(c, r)], b = id[local(c + s, r)], cc = id[local(c + s, r + s)],
                   d = id[local(c, r + s)];
    if (grid_hash(c0 + c + 7919 * s, r) & 1) {
      mesh.add_triangle(a, b, cc);
      mesh.add_triangle(a, cc, d);
    } else {
      mesh.add_triangle(a, b, d);
      mesh.add_triangle(b, cc, d);
    }
  };
  Level fine, coarse;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) quad(fine.mesh, c, r, 1);
  for (int r = 0; r < n; r += 2)
    for (int c = 0; c < n; c += 2) quad(coarse.mesh, c, r, 2);
  fine.mesh.build_twins();
  coarse.mesh.build_twins();
  coarse.tolerance = 5;
  m.levels = {coarse, fine};
  m.points.set_level_sizes(
      {static_cast<std::uint32_t>((n / 2 + 1) * (n / 2 + 1)), static_cast<std::uint32_t>((n + 1) * (n + 1))});
  return m;
}

inline Box2 grid_domain(int tiles, int n) {
  return {kGridX0, kGridY0, kGridX0 + kGridStep * tiles * n, kGridY0 + kGridStep * n};
}

}  // namespace tnm::test
