#pragma once
// Convex hull of scattered points (Andrew's monotone chain, A. M. Andrew 1979, over the
// points that Akl and Toussaint's octagon filter leaves: those strictly inside the hull
// of the 8 extreme points cannot be vertices, so a large cloud costs a pass of at most
// 8 orientations a point and a sort of the few left).
// Guarantee: with the exact orient2d of model/predicates.hpp the result is the exact
// hull of the input doubles: counterclockwise, no repeated closing point, no three
// consecutive vertices collinear. Fewer than 3 vertices means the points span no area.
#include <span>
#include <vector>

#include "core/geometry.hpp"

namespace tnm::io_detail {

std::vector<Vec2> convex_hull(std::span<const Vec3> points);

// The hull of points added in parts: after any sequence of add(), hull() equals
// convex_hull of all of them.
class RunningHull {
 public:
  void add(std::span<const Vec2> points);
  const std::vector<Vec2>& hull() const { return hull_; }

 private:
  std::vector<Vec2> hull_;
};

// Twice the signed area of a closed outline (positive for counterclockwise).
double signed_area2(std::span<const Vec2> ring);

}  // namespace tnm::io_detail
