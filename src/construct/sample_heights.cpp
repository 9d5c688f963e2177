#include "construct/sample_heights.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include "construct/orient.hpp"
#include "construct/point_grid.hpp"
#include "core/error.hpp"

namespace tnm {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<std::uint32_t, K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb>;
using Dt = CGAL::Delaunay_triangulation_2<K, Tds>;

Dt triangulate(std::span<const Vec3> samples, const std::vector<std::uint32_t>* subset) {
  std::vector<std::pair<K::Point_2, std::uint32_t>> pts;
  if (subset) {
    pts.reserve(subset->size());
    for (const std::uint32_t i : *subset) pts.emplace_back(K::Point_2(samples[i].x, samples[i].y), i);
  } else {
    pts.reserve(samples.size());
    for (std::uint32_t i = 0; i < samples.size(); ++i) pts.emplace_back(K::Point_2(samples[i].x, samples[i].y), i);
  }
  Dt dt;
  dt.insert(pts.begin(), pts.end());  // spatially sorted; exact duplicates keep one sample
  return dt;
}

struct Answer {
  double z = 0;
  Box2 disk;          // bounding box of the disk that certifies it (empty box: exact vertex hit)
  bool hull = false;  // the nearest sample's height, outside the convex hull
};

// Interpolated height at p (in the face found, or the nearest sample outside the hull)
// and the box of the disk that answer depends on.
Answer answer(const Dt& dt, std::span<const Vec3> samples, const K::Point_2& p, Dt::Face_handle& hint) {
  Dt::Locate_type lt;
  int li = 0;
  const Dt::Face_handle f = dt.locate(p, lt, li, hint);
  Answer a;
  if (lt == Dt::VERTEX) {
    hint = f;
    a.z = samples[f->vertex(li)->info()].z;
    return a;
  }
  if (lt == Dt::OUTSIDE_CONVEX_HULL || lt == Dt::OUTSIDE_AFFINE_HULL || dt.is_infinite(f)) {
    const Dt::Vertex_handle v = dt.nearest_vertex(p);
    a.z = samples[v->info()].z;
    a.hull = true;
    const double r = std::sqrt(CGAL::squared_distance(p, v->point())) * (1 + 1e-9);
    a.disk = {p.x() - r, p.y() - r, p.x() + r, p.y() + r};
    return a;
  }
  hint = f;
  // The corners in (x, y) order, not the face's: the same triangle found in another
  // triangulation (another window's) starts at another corner, and the height must
  // not change by a rounding with it.
  std::array<const Vec3*, 3> abc{&samples[f->vertex(0)->info()], &samples[f->vertex(1)->info()],
                                 &samples[f->vertex(2)->info()]};
  std::sort(abc.begin(), abc.end(),
            [](const Vec3* a, const Vec3* b) { return a->x != b->x ? a->x < b->x : a->y < b->y; });
  const Vec3& A = *abc[0];
  const Vec3& B = *abc[1];
  const Vec3& C = *abc[2];
  const double det = (B.x - A.x) * (C.y - A.y) - (C.x - A.x) * (B.y - A.y);
  const double lb = ((p.x() - A.x) * (C.y - A.y) - (C.x - A.x) * (p.y() - A.y)) / det;
  const double lc = ((B.x - A.x) * (p.y() - A.y) - (p.x() - A.x) * (B.y - A.y)) / det;
  a.z = A.z + lb * (B.z - A.z) + lc * (C.z - A.z);
  // Circumscribed disk, with a generous margin against rounding.
  const K::Point_2 o = CGAL::circumcenter(f->vertex(0)->point(), f->vertex(1)->point(), f->vertex(2)->point());
  const double r = std::sqrt(CGAL::squared_distance(o, f->vertex(0)->point())) * (1 + 1e-6) + 1e-9;
  a.disk = {o.x() - r, o.y() - r, o.x() + r, o.y() + r};
  if (!std::isfinite(r)) a.disk = {-1e300, -1e300, 1e300, 1e300};
  return a;
}

// Indices of the convex hull vertices of the samples (Andrew's monotone chain over the
// points not strictly inside the octagon of the 8 extreme points, Akl-Toussaint),
// exact orientation. O(n) for the filter, so a DEM's interior costs one pass.
std::vector<std::uint32_t> hull_vertices(std::span<const Vec3> s) {
  const std::uint32_t n = static_cast<std::uint32_t>(s.size());
  std::array<std::uint32_t, 8> ext{};
  auto key = [&](std::uint32_t i, int d) {
    const Vec3& p = s[i];
    switch (d) {
      case 0: return -p.y;
      case 1: return p.x - p.y;
      case 2: return p.x;
      case 3: return p.x + p.y;
      case 4: return p.y;
      case 5: return p.y - p.x;
      case 6: return -p.x;
      default: return -p.x - p.y;
    }
  };
  // The first point of greatest key in each direction, the keys of the best so far kept
  // (one pass; the same points as comparing key(i, d) > key(ext[d], d)).
  std::array<double, 8> best{};
  for (int d = 0; d < 8; ++d) best[d] = key(0, d);
  for (std::uint32_t i = 1; i < n; ++i) {
    const double x = s[i].x, y = s[i].y;
    const std::array<double, 8> k{-y, x - y, x, x + y, y, y - x, -x, -x - y};
    for (int d = 0; d < 8; ++d)
      if (k[d] > best[d]) {
        best[d] = k[d];
        ext[d] = i;
      }
  }
  std::vector<Vec2> oct;
  for (int d = 0; d < 8; ++d)
    if (oct.empty() || !(oct.back() == s[ext[d]].xy())) oct.push_back(s[ext[d]].xy());
  while (oct.size() > 1 && oct.back() == oct.front()) oct.pop_back();
  // A box strictly inside the octagon (its corners are, by exact orientation, and both
  // are convex) answers the test for most points with four comparisons: a raster
  // window's octagon is nearly its bounding rectangle.
  const auto in_octagon = [&](Vec2 p) {
    bool inside = oct.size() >= 3;
    for (std::size_t e = 0; e < oct.size() && inside; ++e)
      inside = orient2d_filtered(oct[e], oct[(e + 1) % oct.size()], p) > 0;
    return inside;
  };
  Box2 inner;
  if (oct.size() >= 3) {
    const auto x = [&](int d) { return s[ext[d]].x; };
    const auto y = [&](int d) { return s[ext[d]].y; };
    Box2 b{std::max({x(5), x(6), x(7)}), std::max({y(7), y(0), y(1)}), std::min({x(1), x(2), x(3)}),
           std::min({y(3), y(4), y(5)})};
    for (const double shrink : {1e-9, 1e-6, 1e-3, 0.05}) {
      const double dx = b.width() * shrink, dy = b.height() * shrink;
      const Box2 c{b.min_x + dx, b.min_y + dy, b.max_x - dx, b.max_y - dy};
      if (!c.empty() && in_octagon({c.min_x, c.min_y}) && in_octagon({c.max_x, c.min_y}) &&
          in_octagon({c.max_x, c.max_y}) && in_octagon({c.min_x, c.max_y})) {
        inner = c;
        break;
      }
    }
  }
  std::vector<std::uint32_t> cand;
  for (std::uint32_t i = 0; i < n; ++i) {
    const Vec3& p = s[i];
    const bool in_box = !inner.empty() && inner.min_x <= p.x && p.x <= inner.max_x && inner.min_y <= p.y &&
                        p.y <= inner.max_y;
    if (!in_box && !in_octagon(p.xy())) cand.push_back(i);
  }
  std::sort(cand.begin(), cand.end(), [&](std::uint32_t a, std::uint32_t b) {
    return s[a].x != s[b].x ? s[a].x < s[b].x : s[a].y < s[b].y;
  });
  std::vector<std::uint32_t> h(2 * cand.size() + 1);
  std::size_t k = 0;
  for (std::size_t pass = 0; pass < 2; ++pass) {
    const std::size_t floor = k;
    for (std::size_t j = 0; j < cand.size(); ++j) {
      const std::uint32_t i = pass == 0 ? cand[j] : cand[cand.size() - 1 - j];
      while (k >= floor + 2 && orient2d_filtered(s[h[k - 2]].xy(), s[h[k - 1]].xy(), s[i].xy()) <= 0) --k;
      h[k++] = i;
    }
    --k;  // the last point starts the other chain
  }
  h.resize(k);
  return h;
}

bool strictly_inside(const Box2& inner, const Box2& outer) {
  return outer.min_x < inner.min_x && inner.max_x < outer.max_x && outer.min_y < inner.min_y &&
         inner.max_y < outer.max_y;
}

}  // namespace

std::vector<double> sample_heights(std::span<const Vec3> samples, std::span<const Vec2> queries, bool local,
                                   const Box2* window, std::vector<std::uint8_t>* certified) {
  std::vector<double> out(queries.size(), std::numeric_limits<double>::quiet_NaN());
  if (certified) certified->assign(queries.size(), 0);
  if (queries.empty()) return out;
  // Whether an answer is the larger set's (window mode), given the region whose samples
  // the triangulation that gave it holds.
  const auto certify = [&](std::size_t k, const Answer& a, const Box2& region) {
    if (!certified) return;
    Box2 known = region;
    if (window)
      known = {std::max(known.min_x, window->min_x), std::max(known.min_y, window->min_y),
               std::min(known.max_x, window->max_x), std::min(known.max_y, window->max_y)};
    (*certified)[k] = a.disk.empty() || (!a.hull && strictly_inside(a.disk, known));
  };
  const double inf = std::numeric_limits<double>::infinity();
  const Box2 everywhere{-inf, -inf, inf, inf};
  std::vector<std::size_t> pending;
  // The neighbourhood pays off while it stays well below the full sample set.
  if (local && queries.size() * 64 < samples.size()) {
    Box2 box;
    for (const Vec3& s : samples) box.expand(s.x, s.y);
    const double spacing = std::sqrt(std::max(box.width() * box.height(), 1e-18) / samples.size());
    // The hull vertices make a subset's hull the full one: a query outside it is
    // outside the full hull too.
    const std::vector<std::uint32_t> hull = hull_vertices(samples);
    // One pass over the queries `which`: the samples within `reach` cells (of `cell`
    // spacings) of each are triangulated with the hull, and the answers whose disk lies
    // in the gathered cells are final. The others go to *left.
    std::vector<std::size_t> which(queries.size());
    for (std::size_t k = 0; k < queries.size(); ++k) which[k] = k;
    const auto pass = [&](double cell, int reach, std::vector<std::size_t>* left) {
      std::vector<Vec2> near;
      near.reserve(which.size());
      for (const std::size_t k : which) near.push_back(queries[k]);
      const PointGrid grid(samples, cell * spacing, near, reach);
      std::vector<std::uint8_t> taken(samples.size(), 0);
      std::vector<std::uint32_t> subset = hull;
      for (const std::uint32_t i : subset) taken[i] = 1;
      for (const Vec2& q : near) {
        const int cx = grid.cell_x(q.x), cy = grid.cell_y(q.y);
        grid.for_each_in_cells(cx - reach, cx + reach, cy - reach, cy + reach, [&](std::uint32_t i) {
          if (!taken[i]) {
            taken[i] = 1;
            subset.push_back(i);
          }
        });
      }
      std::vector<std::uint8_t>().swap(taken);
      const Dt dt = triangulate(samples, &subset);
      if (dt.dimension() != 2) {
        left->insert(left->end(), which.begin(), which.end());
        return;
      }
      Dt::Face_handle hint;
      for (const std::size_t k : which) {
        const Vec2 q = queries[k];
        const Answer a = answer(dt, samples, K::Point_2(q.x, q.y), hint);
        const int cx = grid.cell_x(q.x), cy = grid.cell_y(q.y);
        const Box2 region = grid.cells_region(cx - reach, cx + reach, cy - reach, cy + reach);
        if (a.disk.empty() || strictly_inside(a.disk, region)) {
          out[k] = a.z;
          certify(k, a, region);
        } else {
          left->push_back(k);
        }
      }
    };
    // First the 3 x 3 cells of 1.5 spacings around each query: on a raster its
    // triangle's disk (radius 0.71 spacings, through the query's cell corners) lies
    // within 1.42 spacings of it, inside those cells; on evenly scattered points nearly
    // always too. The few left (sparse or uneven data, anisotropic posts) get 5 x 5
    // cells of 2 spacings, then the full triangulation. A triangle whose disk lies in
    // the gathered samples is the full set's whichever pass finds it, so the passes
    // change which triangulation answers, not the answer (and each pass gathers less:
    // 12 samples a query instead of 18 on the bench's rasters, 0.17 -> 0.09 s).
    for (const auto& [cell, reach] : {std::pair{1.5, 1}, std::pair{2.0, 2}}) {
      pass(cell, reach, &pending);
      which.swap(pending);
      pending.clear();
      if (which.empty()) return out;
    }
    pending.swap(which);
  } else {
    pending.resize(queries.size());
    for (std::size_t k = 0; k < queries.size(); ++k) pending[k] = k;
  }
  const Dt dt = triangulate(samples, nullptr);
  if (dt.dimension() < 2) {
    if (certified) return out;
    throw InputError("terrain: fewer than 3 non-collinear samples, cannot interpolate heights");
  }
  Dt::Face_handle hint;
  for (const std::size_t k : pending) {
    const Answer a = answer(dt, samples, K::Point_2(queries[k].x, queries[k].y), hint);
    out[k] = a.z;
    certify(k, a, everywhere);
  }
  return out;
}

}  // namespace tnm
