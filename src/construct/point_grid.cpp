#include "construct/point_grid.hpp"

#include <cmath>
#include <limits>


namespace tnm {

PointGrid::PointGrid(std::span<const Vec3> points, double cell) : PointGrid(points, cell, {}, -1) {}

PointGrid::PointGrid(std::span<const Vec3> points, double cell, std::span<const Vec2> near, int reach) {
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
  // reach < 0: every cell; else the cells near the `near` points.
  std::vector<std::uint8_t> wanted;
  if (reach >= 0) {
    wanted.assign(cells, 0);
    for (const Vec2& q : near) {
      const int x = cx(q.x), y = cy(q.y);
      for (int j = std::max(y - reach, 0); j <= std::min(y + reach, ny_ - 1); ++j)
        std::fill(wanted.begin() + static_cast<std::ptrdiff_t>(j) * nx_ + std::max(x - reach, 0),
                  wanted.begin() + static_cast<std::ptrdiff_t>(j) * nx_ + std::min(x + reach, nx_ - 1) + 1,
                  1);
    }
  }
  // Counting sort by cell, filled backwards from each cell's end so that a cell lists
  // its points in ascending order; cells are recomputed rather than stored (fresh
  // memory costs more than the arithmetic).
  auto cell_of = [&](const Vec3& p) { return static_cast<std::size_t>(cy(p.y)) * nx_ + cx(p.x); };
  start_.reserve(cells + 1);
  start_.assign(cells + 1, 0);
  if (wanted.empty()) {
    for (const Vec3& p : points) ++start_[cell_of(p)];
    for (std::size_t c = 1; c < cells; ++c) start_[c] += start_[c - 1];
    items_.reserve(points.size());
    items_.resize(points.size());
    for (std::size_t i = points.size(); i-- > 0;)
      items_[--start_[cell_of(points[i])]] = static_cast<std::uint32_t>(i);
  } else {                                                      // few points kept: their cells are stored
    std::vector<std::pair<std::uint32_t, std::uint32_t>> kept;  // (cell, point)
    for (std::uint32_t i = 0; i < points.size(); ++i)
      if (const std::size_t c = cell_of(points[i]); wanted[c]) {
        ++start_[c];
        kept.push_back({static_cast<std::uint32_t>(c), i});
      }
    for (std::size_t c = 1; c < cells; ++c) start_[c] += start_[c - 1];
    items_.resize(kept.size());
    for (std::size_t k = kept.size(); k-- > 0;) items_[--start_[kept[k].first]] = kept[k].second;
  }
  start_[cells] = static_cast<std::uint32_t>(items_.size());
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
