#include "io/convex_hull.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "model/predicates.hpp"

namespace tnm::io_detail {

namespace {

// Andrew's monotone chain over p (sorted and deduplicated here).
std::vector<Vec2> monotone_chain(std::vector<Vec2> p) {
  std::sort(p.begin(), p.end(), [](Vec2 a, Vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  std::vector<Vec2> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {  // lower chain
    while (k >= 2 && orient2d(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {  // upper chain
    while (k >= lower && orient2d(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);  // the last point is the first one again
  return h;
}

// The points of a and b that may be hull vertices of them all: those not strictly
// inside the hull of the points extreme in x, y, x + y and x - y (Akl and Toussaint's
// filter; that hull's vertices are input points, so a point strictly inside it is
// strictly inside the hull of all). A pass of at most 8 orientations a point.
std::vector<Vec2> candidates(std::span<const Vec2> a, std::span<const Vec2> b) {
  std::array<Vec2, 8> ext;
  bool any = false;
  const auto see = [&](const Vec2& p) {
    if (!any) {
      ext.fill(p);
      any = true;
      return;
    }
    if (p.x < ext[0].x) ext[0] = p;
    if (p.x > ext[1].x) ext[1] = p;
    if (p.y < ext[2].y) ext[2] = p;
    if (p.y > ext[3].y) ext[3] = p;
    if (p.x + p.y < ext[4].x + ext[4].y) ext[4] = p;
    if (p.x + p.y > ext[5].x + ext[5].y) ext[5] = p;
    if (p.x - p.y < ext[6].x - ext[6].y) ext[6] = p;
    if (p.x - p.y > ext[7].x - ext[7].y) ext[7] = p;
  };
  for (const Vec2& p : a) see(p);
  for (const Vec2& p : b) see(p);
  std::vector<Vec2> oct;
  if (any) oct = monotone_chain(std::vector<Vec2>(ext.begin(), ext.end()));
  std::vector<Vec2> out;
  const auto keep = [&](const Vec2& p) {
    bool inside = oct.size() >= 3;
    for (std::size_t i = 0, n = oct.size(); inside && i < n; ++i)
      inside = orient2d_filtered(oct[i], oct[(i + 1) % n], p) > 0;
    if (!inside) out.push_back(p);
  };
  for (const Vec2& p : a) keep(p);
  for (const Vec2& p : b) keep(p);
  return out;
}

}  // namespace

std::vector<Vec2> convex_hull(std::span<const Vec3> points) {
  std::vector<Vec2> p;
  p.reserve(points.size());
  for (const Vec3& q : points) p.push_back(q.xy());
  if (p.size() <= 64) return monotone_chain(std::move(p));
  return monotone_chain(candidates(p, {}));
}

void RunningHull::add(std::span<const Vec2> points) { hull_ = monotone_chain(candidates(hull_, points)); }

double signed_area2(std::span<const Vec2> ring) {
  double a = 0;
  for (std::size_t i = 0, n = ring.size(); i < n; ++i) {
    const Vec2 p = ring[i], q = ring[(i + 1) % n];
    a += (p.x - ring[0].x) * (q.y - ring[0].y) - (q.x - ring[0].x) * (p.y - ring[0].y);
  }
  return a;
}

}  // namespace tnm::io_detail
