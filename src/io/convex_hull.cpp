#include "io/convex_hull.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "model/predicates.hpp"

namespace tnm::io_detail {

std::vector<Vec2> convex_hull(std::span<const Vec3> points) {
  std::vector<Vec2> p;
  p.reserve(points.size());
  for (const Vec3& q : points) p.push_back(q.xy());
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

namespace {

// orient2d(a, b, p) > 0, decided in doubles when Shewchuk's error bound (ccwerrboundA)
// allows, else exactly.
bool left_of(Vec2 a, Vec2 b, Vec2 p) {
  const double l = (b.x - a.x) * (p.y - a.y), r = (b.y - a.y) * (p.x - a.x), det = l - r;
  constexpr double kEps = 0x1p-53, kBound = (3 + 16 * kEps) * kEps;
  const double bound = kBound * (std::abs(l) + std::abs(r));
  if (det > bound) return true;
  if (det < -bound) return false;
  return orient2d(a, b, p) > 0;
}

}  // namespace

void RunningHull::add(std::span<const Vec2> points) {
  // The octagon of the points extreme in x, y, x + y and x - y among the hull so far and
  // the new points (Akl and Toussaint's filter): a point strictly inside it is strictly
  // inside the hull of all, so it is left out before the sort.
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
  for (const Vec2& h : hull_) see(h);
  for (const Vec2& p : points) see(p);
  // Their hull: strictly convex, counterclockwise, its vertices input points.
  std::vector<Vec2> oct;
  if (any) {
    std::array<Vec3, 8> e;
    for (std::size_t k = 0; k < 8; ++k) e[k] = {ext[k].x, ext[k].y, 0};
    oct = convex_hull(e);
    if (oct.size() < 3) oct.clear();
  }
  const auto inside = [&](const Vec2& p) {
    for (std::size_t i = 0, n = oct.size(); i < n; ++i)
      if (!left_of(oct[i], oct[(i + 1) % n], p)) return false;
    return true;
  };
  buf_.clear();
  for (const Vec2& h : hull_) buf_.push_back({h.x, h.y, 0});
  for (const Vec2& p : oct) buf_.push_back({p.x, p.y, 0});
  for (const Vec2& p : points)
    if (oct.empty() || !inside(p)) buf_.push_back({p.x, p.y, 0});
  hull_ = convex_hull(buf_);
}

double signed_area2(std::span<const Vec2> ring) {
  double a = 0;
  for (std::size_t i = 0, n = ring.size(); i < n; ++i) {
    const Vec2 p = ring[i], q = ring[(i + 1) % n];
    a += (p.x - ring[0].x) * (q.y - ring[0].y) - (q.x - ring[0].x) * (p.y - ring[0].y);
  }
  return a;
}

}  // namespace tnm::io_detail
