#pragma once
// Convex hull of scattered points (Andrew's monotone chain, A. M. Andrew 1979).
// Guarantee: with the exact orient2d of model/predicates.hpp the result is the exact
// hull of the input doubles: counterclockwise, no repeated closing point, no three
// consecutive vertices collinear. Fewer than 3 vertices means the points span no area.
#include <span>
#include <vector>

#include "core/geometry.hpp"

namespace tnm::io_detail {

std::vector<Vec2> convex_hull(std::span<const Vec3> points);

// The hull of points added in parts: after any sequence of add(), hull() equals
// convex_hull of all of them. A part's points strictly inside the octagon of the hull's
// extreme vertices (exact orientation) cannot be vertices and are left out first, so a
// large cloud costs a pass of 8 orientations a point, not a sort of every part.
class RunningHull {
 public:
  void add(std::span<const Vec2> points);
  const std::vector<Vec2>& hull() const { return hull_; }

 private:
  std::vector<Vec2> hull_;
  std::vector<Vec3> buf_;
};

// Twice the signed area of a closed outline (positive for counterclockwise).
double signed_area2(std::span<const Vec2> ring);

}  // namespace tnm::io_detail
