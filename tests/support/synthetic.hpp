#pragma once
// Seeded synthetic inputs for tests: fractal height grids and random polylines.
// Everything is a pure function of its arguments (same seed, same output).
#include <cstdint>
#include <vector>

#include "core/geometry.hpp"

namespace tnm::test {

struct Grid {
  int cols = 0, rows = 0;
  double spacing = 1, x0 = 0, y0 = 0;   // post (c, r) at (x0 + c*spacing, y0 + r*spacing)
  std::vector<double> z;                // row-major, row 0 at y0 (south)
  double at(int c, int r) const { return z[static_cast<std::size_t>(r) * cols + c]; }
  Vec3 post(int c, int r) const { return {x0 + c * spacing, y0 + r * spacing, at(c, r)}; }
  std::vector<Vec3> posts() const;
};

// Fractal terrain (sum of octaves of seeded value noise), heights in [0, relief].
Grid fractal_grid(int cols, int rows, double spacing, std::uint32_t seed, double relief = 100.0);

// A random polyline of n vertices inside box (a bounded random walk), z = NaN.
std::vector<Vec3> random_polyline(const Box2& box, int n, std::uint32_t seed);

// Small deterministic PRNG (splitmix64) for tests.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next();
  double uniform(double lo = 0, double hi = 1) { return lo + (hi - lo) * (next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t s_;
};

}  // namespace tnm::test
