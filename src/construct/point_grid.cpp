#include "construct/point_grid.hpp"

#include <cmath>
#include <limits>


namespace tnm {

PointGrid::PointGrid(std::span<const Vec3> points, double cell) {
  for (const Vec3& p : points) box_.expand(p.x, p.y);
  if (points.empty()) {
    start_.assign(2, 0);
    return;
  }
  const double w = std::max(box_.width(), 1e-9), h = std::max(box_.height(), 1e-9);
  // At most about 2 cells per point and 2^26 cells in all.
  const double max_cells = std::min(2.0 * static_cast<double>(points.size()) + 16.0, 67108864.0);
  cell_ = std::max(cell, 1e-12);
  while ((std::floor(w / cell_) + 1) * (std::floor(h / cell_) + 1) > max_cells) cell_ *= 1.5;
  nx_ = static_cast<int>(std::floor(w / cell_)) + 1;
  ny_ = static_cast<int>(std::floor(h / cell_)) + 1;
  const std::size_t cells = static_cast<std::size_t>(nx_) * ny_;
  // Counting sort by cell, filled backwards from each cell's end so that a cell lists
  // its points in ascending order; cells are recomputed rather than stored (fresh
  // memory costs more than the arithmetic).
  auto cell_of = [&](const Vec3& p) { return static_cast<std::size_t>(cy(p.y)) * nx_ + cx(p.x); };
  start_.reserve(cells + 1);
  start_.assign(cells + 1, 0);
  for (const Vec3& p : points) ++start_[cell_of(p)];
  for (std::size_t c = 1; c < cells; ++c) start_[c] += start_[c - 1];
  items_.reserve(points.size());
  items_.resize(points.size());
  for (std::size_t i = points.size(); i-- > 0;) items_[--start_[cell_of(points[i])]] = static_cast<std::uint32_t>(i);
  start_[cells] = static_cast<std::uint32_t>(points.size());
}

Box2 PointGrid::cells_region(int x0, int x1, int y0, int y1) const {
  constexpr double inf = std::numeric_limits<double>::infinity();
  // Shrunk by a margin far above the rounding of the cell index computation.
  const double m = 1e-6 * cell_;
  Box2 r;
  r.min_x = x0 <= 0 ? -inf : box_.min_x + x0 * cell_ + m;
  r.max_x = x1 >= nx_ - 1 ? inf : box_.min_x + (x1 + 1) * cell_ - m;
  r.min_y = y0 <= 0 ? -inf : box_.min_y + y0 * cell_ + m;
  r.max_y = y1 >= ny_ - 1 ? inf : box_.min_y + (y1 + 1) * cell_ - m;
  return r;
}

}  // namespace tnm
