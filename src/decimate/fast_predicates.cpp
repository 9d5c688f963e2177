#include "decimate/fast_predicates.hpp"

// The one translation unit of decimate that includes CGAL (compile time).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

namespace tnm {

int incircle_exact(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  const K::Point_2 p(a.x, a.y), q(b.x, b.y), r(c.x, c.y), t(d.x, d.y);
  return static_cast<int>(CGAL::side_of_oriented_circle(p, q, r, t));
}

}  // namespace tnm
