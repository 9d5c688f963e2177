#pragma once
// Uniform bucket grid over the xy of a point set (compressed rows: one offset per cell
// and the point indices sorted by cell), for neighbourhood queries in O(1) per cell.
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "core/geometry.hpp"

namespace tnm {

class PointGrid {
 public:
  // cell: edge length of a bucket (> 0); it is enlarged if the grid would get far
  // more cells than points.
  PointGrid(std::span<const Vec3> points, double cell);
  // The same grid (bounds, cell size, cell indices) with only the points of the cells
  // within `reach` cells of those of the `near` points in it: the others' cells are
  // empty. For a few neighbourhoods of a large point set.
  PointGrid(std::span<const Vec3> points, double cell, std::span<const Vec2> near, int reach);

  const Box2& bounds() const { return box_; }
  double cell() const { return cell_; }
  int cells_x() const { return nx_; }
  int cells_y() const { return ny_; }
  int cell_x(double x) const { return cx(x); }
  int cell_y(double y) const { return cy(y); }

  // Calls f(index) for every point in cells [x0, x1] x [y0, y1] (clamped to the grid).
  template <class F>
  void for_each_in_cells(int x0, int x1, int y0, int y1, F&& f) const {
    x0 = std::max(x0, 0), y0 = std::max(y0, 0), x1 = std::min(x1, nx_ - 1), y1 = std::min(y1, ny_ - 1);
    for (int y = y0; y <= y1; ++y) {
      const std::size_t row = static_cast<std::size_t>(y) * nx_;
      for (std::uint32_t i = start_[row + x0]; i < start_[row + x1 + 1]; ++i) f(items_[i]);
    }
  }

  // The region whose points all lie in cells [x0, x1] x [y0, y1]: their extent, made
  // unbounded on the sides where the range reaches the edge of the grid.
  Box2 cells_region(int x0, int x1, int y0, int y1) const;

  // Calls f(index) for every point in a cell that overlaps b (a superset of the
  // points inside b).
  template <class F>
  void for_each_in_box(const Box2& b, F&& f) const {
    if (box_.empty() || !b.intersects(box_)) return;
    const int x0 = cx(b.min_x), x1 = cx(b.max_x), y0 = cy(b.min_y), y1 = cy(b.max_y);
    for (int y = y0; y <= y1; ++y) {
      const std::size_t row = static_cast<std::size_t>(y) * nx_;
      for (std::uint32_t i = start_[row + x0]; i < start_[row + x1 + 1]; ++i) f(items_[i]);
    }
  }

 private:
  int cx(double x) const { return std::clamp(static_cast<int>((x - box_.min_x) / cell_), 0, nx_ - 1); }
  int cy(double y) const { return std::clamp(static_cast<int>((y - box_.min_y) / cell_), 0, ny_ - 1); }

  Box2 box_;
  double cell_ = 1;
  int nx_ = 1, ny_ = 1;
  std::vector<std::uint32_t> start_;  // nx*ny + 1 offsets, row-major
  std::vector<std::uint32_t> items_;
};

}  // namespace tnm
