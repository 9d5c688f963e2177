#include "model/predicates.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

namespace tnm {
namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
K::Point_2 pt(Vec2 p) { return {p.x, p.y}; }
}  // namespace

int orient2d(Vec2 a, Vec2 b, Vec2 c) {
  return static_cast<int>(CGAL::orientation(pt(a), pt(b), pt(c)));
}

bool segments_intersect(Vec2 p, Vec2 q, Vec2 r, Vec2 s) {
  return CGAL::do_intersect(K::Segment_2(pt(p), pt(q)), K::Segment_2(pt(r), pt(s)));
}

}  // namespace tnm
