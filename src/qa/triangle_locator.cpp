#include "qa/triangle_locator.hpp"

#include <algorithm>
#include <cmath>

namespace tnm {

TriangleLocator::TriangleLocator(const Mesh& mesh, const PointStore& points) : mesh_(mesh), points_(points) {
  const std::size_t nt = mesh.num_triangles();
  for (TriangleId t = 0; t < nt; ++t)
    for (int i = 0; i < 3; ++i) box_.expand(points[mesh.vertex(t, i)].x, points[mesh.vertex(t, i)].y);
  if (nt == 0) return;
  const double w = std::max(box_.width(), 1e-9), h = std::max(box_.height(), 1e-9);
  const double cells = static_cast<double>(nt);
  nx_ = std::clamp(static_cast<int>(std::sqrt(cells * w / h)), 1, 4096);
  ny_ = std::clamp(static_cast<int>(cells / nx_), 1, 4096);
  cw_ = w / nx_;
  ch_ = h / ny_;
  start_.assign(static_cast<std::size_t>(nx_) * ny_ + 1, 0);
  // Two passes (count, then fill): one flat array of triangle ids per cell.
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<std::uint32_t> fill;
    if (pass == 1) {
      for (std::size_t i = 1; i < start_.size(); ++i) start_[i] += start_[i - 1];
      items_.resize(start_.back());
      fill.assign(start_.begin(), start_.end() - 1);
    }
    for (TriangleId t = 0; t < nt; ++t) {
      Box2 tb;
      for (int i = 0; i < 3; ++i) tb.expand(points[mesh.vertex(t, i)].x, points[mesh.vertex(t, i)].y);
      for (int y = cell_y(tb.min_y); y <= cell_y(tb.max_y); ++y)
        for (int x = cell_x(tb.min_x); x <= cell_x(tb.max_x); ++x) {
          const std::size_t c = static_cast<std::size_t>(y) * nx_ + x;
          if (pass == 0)
            ++start_[c + 1];
          else
            items_[fill[c]++] = t;
        }
    }
  }
}

int TriangleLocator::cell_x(double x) const {
  return std::clamp(static_cast<int>((x - box_.min_x) / cw_), 0, nx_ - 1);
}
int TriangleLocator::cell_y(double y) const {
  return std::clamp(static_cast<int>((y - box_.min_y) / ch_), 0, ny_ - 1);
}

TriangleId TriangleLocator::locate(double x, double y) const {
  if (items_.empty() || !box_.contains(x, y)) return kNone;
  const std::size_t c = static_cast<std::size_t>(cell_y(y)) * nx_ + cell_x(x);
  // The triangle with the largest smallest barycentric coordinate: on a shared edge
  // both neighbours qualify and either gives the same height up to rounding.
  TriangleId best = kNone;
  double best_min = -1e-9;
  for (std::uint32_t i = start_[c]; i < start_[c + 1]; ++i) {
    const TriangleId t = items_[i];
    const Vec3 &a = points_[mesh_.vertex(t, 0)], &b = points_[mesh_.vertex(t, 1)],
               &d = points_[mesh_.vertex(t, 2)];
    const double det = (b.x - a.x) * (d.y - a.y) - (d.x - a.x) * (b.y - a.y);
    if (det == 0) continue;
    const double l1 = ((x - a.x) * (d.y - a.y) - (d.x - a.x) * (y - a.y)) / det;
    const double l2 = ((b.x - a.x) * (y - a.y) - (x - a.x) * (b.y - a.y)) / det;
    const double m = std::min({1 - l1 - l2, l1, l2});
    if (m >= best_min) {
      best_min = m;
      best = t;
      if (m > 0) break;  // strictly inside: no other triangle holds the point
    }
  }
  return best;
}

std::optional<double> TriangleLocator::height(double x, double y) const {
  const TriangleId t = locate(x, y);
  if (t == kNone) return std::nullopt;
  const Vec3 &a = points_[mesh_.vertex(t, 0)], &b = points_[mesh_.vertex(t, 1)],
             &d = points_[mesh_.vertex(t, 2)];
  const double det = (b.x - a.x) * (d.y - a.y) - (d.x - a.x) * (b.y - a.y);
  const double l1 = ((x - a.x) * (d.y - a.y) - (d.x - a.x) * (y - a.y)) / det;
  const double l2 = ((b.x - a.x) * (y - a.y) - (x - a.x) * (b.y - a.y)) / det;
  return (1 - l1 - l2) * a.z + l1 * b.z + l2 * d.z;
}

}  // namespace tnm
