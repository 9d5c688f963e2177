// line_vertices (tile_support.hpp): a border's finest vertices from the Delaunay
// triangulation of the samples around it (TILING.md pass 4). Every quantity depends
// only on the sample set, not on CGAL's iteration order: samples are deduplicated in
// (x, y, index) order before insertion, each edge is oriented from its lower to its
// higher coordinate across the line before the crossing is computed, and the result is
// sorted with a total order, so both tiles of a border get bit-identical vertices.
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <tuple>

#include "construct/tile_support.hpp"
#include "core/error.hpp"

namespace tnm {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<std::uint32_t, K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb>;
using Dt = CGAL::Delaunay_triangulation_2<K, Tds>;

// The answer without a triangulation, when no Delaunay edge can cross the line: every
// sample within snap_eps of the line lies exactly on it, the nearest of the others is
// h away, and the samples on it cover [w_lo, w_hi] with gaps under 2h (a line through a
// row of posts). Proof: an edge crossing the line joins samples at least h away on
// either side, so every circle through its ends cuts the line in a chord of length
// >= 2 sqrt(h * h) = 2h (the power of the line's points: the chord's halves multiply to
// the product of the circle's extents either side, each >= h); the chord holds the
// crossing, so it holds a sample on the line in its interior, inside the circle: the
// edge is not Delaunay. Then the result is those samples, one per position (the first
// in index order, as the deduplication below keeps), and nullopt otherwise.
std::optional<std::vector<Vec3>> on_line_samples(std::span<const Vec3> samples, bool vertical, double u0,
                                                 double w_lo, double w_hi, double snap_eps) {
  double h = std::numeric_limits<double>::infinity();
  std::vector<std::pair<double, std::uint32_t>> on;  // (w, index)
  for (std::uint32_t i = 0; i < samples.size(); ++i) {
    const Vec3& p = samples[i];
    const double d = std::abs((vertical ? p.x : p.y) - u0);
    if (d == 0)
      on.push_back({vertical ? p.y : p.x, i});
    else if (d <= snap_eps)
      return std::nullopt;
    else
      h = std::min(h, d);
  }
  if (on.size() < 2 || !std::isfinite(h)) return std::nullopt;
  std::sort(on.begin(), on.end());
  on.erase(std::unique(on.begin(), on.end(), [](const auto& x, const auto& y) { return x.first == y.first; }),
           on.end());
  if (on.front().first > w_lo || on.back().first < w_hi) return std::nullopt;
  for (std::size_t k = 0; k + 1 < on.size(); ++k)
    if (on[k + 1].first > w_lo && on[k].first < w_hi && !(on[k + 1].first - on[k].first < 2 * h))
      return std::nullopt;
  std::vector<Vec3> out;
  for (const auto& [w, i] : on)
    if (w_lo <= w && w <= w_hi) out.push_back(samples[i]);
  return out;
}

}  // namespace

std::vector<Vec3> line_vertices(std::span<const Vec3> samples, Vec2 a, Vec2 b, double snap_eps) {
  if (!(a.x == b.x || a.y == b.y))
    throw RuntimeError(fmt::format("line_vertices: segment ({}, {})-({}, {}) is not axis-aligned", a.x, a.y, b.x, b.y));
  // u: the coordinate across the line, w: along it.
  const bool vertical = a.x == b.x;
  auto u_of = [&](const Vec3& p) { return vertical ? p.x : p.y; };
  auto w_of = [&](const Vec3& p) { return vertical ? p.y : p.x; };
  const double u0 = vertical ? a.x : a.y;
  const double wa = vertical ? a.y : a.x, wb = vertical ? b.y : b.x;
  const double w_lo = std::min(wa, wb), w_hi = std::max(wa, wb);
  auto make = [&](double w, double z) { return vertical ? Vec3{u0, w, z} : Vec3{w, u0, z}; };
  if (auto on = on_line_samples(samples, vertical, u0, w_lo, w_hi, snap_eps)) {
    // (Two samples on the line and one off it span a triangle, as the DT path needs.)
    if (wb < wa) std::reverse(on->begin(), on->end());
    return std::move(*on);
  }

  std::vector<std::uint32_t> order(samples.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t i, std::uint32_t j) {
    return std::tie(samples[i].x, samples[i].y, i) < std::tie(samples[j].x, samples[j].y, j);
  });
  std::vector<std::pair<K::Point_2, std::uint32_t>> pts;
  for (std::size_t k = 0; k < order.size(); ++k)
    if (k == 0 || samples[order[k]].xy() != samples[order[k - 1]].xy())
      pts.emplace_back(K::Point_2(samples[order[k]].x, samples[order[k]].y), order[k]);
  Dt dt;
  dt.insert(pts.begin(), pts.end());
  if (dt.dimension() < 2) return {};

  struct Found {
    double w, z;
    int kind;  // 0 = a sample on the line, 1 = an edge crossing
  };
  std::vector<Found> found;
  for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v) {
    const Vec3& p = samples[v->info()];
    const double w = w_of(p);
    if (std::abs(u_of(p) - u0) <= snap_eps && w_lo <= w && w <= w_hi) found.push_back({w, p.z, 0});
  }
  for (auto e = dt.finite_edges_begin(); e != dt.finite_edges_end(); ++e) {
    const Vec3* p = &samples[e->first->vertex(Dt::cw(e->second))->info()];
    const Vec3* q = &samples[e->first->vertex(Dt::ccw(e->second))->info()];
    if (u_of(*p) > u_of(*q)) std::swap(p, q);
    if (!(u_of(*p) < u0 - snap_eps && u_of(*q) > u0 + snap_eps)) continue;
    const double t = (u0 - u_of(*p)) / (u_of(*q) - u_of(*p));
    const double w = w_of(*p) + t * (w_of(*q) - w_of(*p));
    if (w_lo <= w && w <= w_hi) found.push_back({w, p->z + t * (q->z - p->z), 1});
  }
  const bool ascending = wb >= wa;
  std::sort(found.begin(), found.end(), [&](const Found& x, const Found& y) {
    if (x.w != y.w) return ascending ? x.w < y.w : x.w > y.w;
    return std::tie(x.kind, x.z) < std::tie(y.kind, y.z);
  });
  std::vector<Vec3> out;
  out.reserve(found.size());
  for (std::size_t k = 0; k < found.size(); ++k)
    if (k == 0 || found[k].w != found[k - 1].w) out.push_back(make(found[k].w, found[k].z));
  return out;
}

}  // namespace tnm
