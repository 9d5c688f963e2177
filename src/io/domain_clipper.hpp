#pragma once
// Clips polylines to the terrain domain outline (a simple polygon, counterclockwise).
// Pieces keep the digitized direction and order, every original vertex inside (or on)
// the outline unchanged, and gain one interpolated vertex (x, y and z) where the line
// crosses the outline. Edge candidates come from a bucket grid over the outline; the
// existence of each crossing is decided exactly (segments_intersect), its position is
// rounded once.
#include <cstdint>
#include <span>
#include <vector>

#include "core/geometry.hpp"

namespace tnm::io_detail {

class DomainClipper {
 public:
  // outline: counterclockwise, no repeated closing point, at least 3 vertices.
  explicit DomainClipper(std::vector<Vec2> outline);

  struct Piece {
    std::vector<Vec3> points;
    bool clipped_start = false;  // starts on the outline (cut there, or the line began on it)
    bool clipped_end = false;
    bool whole = false;  // the piece is the entire input line, untouched
  };

  const std::vector<Vec2>& outline() const { return outline_; }
  const Box2& box() const { return box_; }
  // Distance below which a point counts as lying on the outline.
  double tolerance() const { return tol_; }

  // Inside or on the outline (within tolerance()).
  bool contains(Vec2 p) const;
  bool on_outline(Vec2 p) const;

  // The parts of an open polyline (consecutive points distinct) inside or on the
  // outline, in digitized order.
  std::vector<Piece> clip(std::span<const Vec3> line) const;

 private:
  template <class F>
  void for_edges_near(const Box2& b, F&& f) const;

  std::vector<Vec2> outline_;
  Box2 box_;
  double tol_ = 0;
  int cols_ = 1, rows_ = 1;
  double sx_ = 1, sy_ = 1;
  std::vector<std::uint32_t> cell_start_, cell_items_;  // edges per grid cell (CSR)
  // Per-edge query stamps: queries mutate them, so one clipper serves one thread.
  mutable std::vector<std::uint32_t> seen_;
  mutable std::uint32_t stamp_ = 0;
};

}  // namespace tnm::io_detail
