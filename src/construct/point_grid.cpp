#include "construct/point_grid.hpp"

#include <cmath>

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
  start_.assign(cells + 1, 0);
  std::vector<std::uint32_t> cell_of(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    cell_of[i] = static_cast<std::uint32_t>(static_cast<std::size_t>(cy(points[i].y)) * nx_ + cx(points[i].x));
    ++start_[cell_of[i] + 1];
  }
  for (std::size_t c = 1; c <= cells; ++c) start_[c] += start_[c - 1];
  items_.resize(points.size());
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < points.size(); ++i) items_[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
}

}  // namespace tnm
