#include "construct/sample_heights.hpp"

#include <cstdint>
#include <utility>

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include "core/error.hpp"

namespace tnm {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<std::uint32_t, K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb>;
using Dt = CGAL::Delaunay_triangulation_2<K, Tds>;

}  // namespace

std::vector<double> sample_heights(std::span<const Vec3> samples, std::span<const Vec2> queries) {
  std::vector<double> out(queries.size());
  if (queries.empty()) return out;
  std::vector<std::pair<K::Point_2, std::uint32_t>> pts;
  pts.reserve(samples.size());
  for (std::uint32_t i = 0; i < samples.size(); ++i) pts.emplace_back(K::Point_2(samples[i].x, samples[i].y), i);
  Dt dt;
  dt.insert(pts.begin(), pts.end());  // spatially sorted; exact duplicates keep one sample
  if (dt.dimension() < 2) throw InputError("terrain: fewer than 3 non-collinear samples, cannot interpolate heights");

  Dt::Face_handle hint;
  for (std::size_t q = 0; q < queries.size(); ++q) {
    const K::Point_2 p(queries[q].x, queries[q].y);
    Dt::Locate_type lt;
    int li = 0;
    const Dt::Face_handle f = dt.locate(p, lt, li, hint);
    if (lt == Dt::VERTEX) {
      out[q] = samples[f->vertex(li)->info()].z;
      hint = f;
      continue;
    }
    if (lt == Dt::OUTSIDE_CONVEX_HULL || lt == Dt::OUTSIDE_AFFINE_HULL || dt.is_infinite(f)) {
      out[q] = samples[dt.nearest_vertex(p)->info()].z;
      continue;
    }
    hint = f;
    const Vec3& a = samples[f->vertex(0)->info()];
    const Vec3& b = samples[f->vertex(1)->info()];
    const Vec3& c = samples[f->vertex(2)->info()];
    const double det = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
    const double lb = ((p.x() - a.x) * (c.y - a.y) - (c.x - a.x) * (p.y() - a.y)) / det;
    const double lc = ((b.x - a.x) * (p.y() - a.y) - (p.x() - a.x) * (b.y - a.y)) / det;
    out[q] = a.z + lb * (b.z - a.z) + lc * (c.z - a.z);
  }
  return out;
}

}  // namespace tnm
