#include "support/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tnm::test {

std::uint64_t Rng::next() {
  std::uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::vector<Vec3> Grid::posts() const {
  std::vector<Vec3> out;
  out.reserve(z.size());
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) out.push_back(post(c, r));
  return out;
}

namespace {

double lattice(std::uint32_t seed, int i, int j) {
  std::uint64_t h = seed * 0x9E3779B97F4A7C15ull ^ (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) ^
                    static_cast<std::uint32_t>(j);
  Rng r(h);
  return r.uniform();
}

double value_noise(std::uint32_t seed, double x, double y) {
  const int i = static_cast<int>(std::floor(x)), j = static_cast<int>(std::floor(y));
  const double fx = x - i, fy = y - j;
  const double sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
  const double a = lattice(seed, i, j), b = lattice(seed, i + 1, j);
  const double c = lattice(seed, i, j + 1), d = lattice(seed, i + 1, j + 1);
  return (a * (1 - sx) + b * sx) * (1 - sy) + (c * (1 - sx) + d * sx) * sy;
}

}  // namespace

Grid fractal_grid(int cols, int rows, double spacing, std::uint32_t seed, double relief) {
  Grid g;
  g.cols = cols;
  g.rows = rows;
  g.spacing = spacing;
  g.z.resize(static_cast<std::size_t>(cols) * rows);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  const double base = 1.0 / std::max(8.0, std::max(cols, rows) / 4.0);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      double v = 0, amp = 1, f = base;
      for (int o = 0; o < 6; ++o) {
        v += amp * value_noise(seed + 17 * o, c * f, r * f);
        amp *= 0.5;
        f *= 2;
      }
      g.z[static_cast<std::size_t>(r) * cols + c] = v;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  for (auto& v : g.z) v = hi > lo ? (v - lo) / (hi - lo) * relief : 0;
  return g;
}

std::vector<Vec3> random_polyline(const Box2& box, int n, std::uint32_t seed) {
  Rng rng(seed);
  std::vector<Vec3> out;
  double x = rng.uniform(box.min_x, box.max_x), y = rng.uniform(box.min_y, box.max_y);
  const double step = 0.05 * std::min(box.width(), box.height());
  double heading = rng.uniform(0, 2 * M_PI);
  for (int i = 0; i < n; ++i) {
    out.push_back({x, y, std::numeric_limits<double>::quiet_NaN()});
    heading += rng.uniform(-0.6, 0.6);
    double nx = x + step * std::cos(heading), ny = y + step * std::sin(heading);
    if (!box.contains(nx, ny)) {
      heading += M_PI;
      nx = std::clamp(x + step * std::cos(heading), box.min_x, box.max_x);
      ny = std::clamp(y + step * std::sin(heading), box.min_y, box.max_y);
    }
    x = nx;
    y = ny;
  }
  return out;
}

}  // namespace tnm::test
