// Constrained Delaunay triangulation with exact constraint intersections.
//
// CGAL's Constrained_triangulation_plus_2 (exact predicates) keeps, for every input
// polyline, the list of its vertices including those created where constraints cross,
// and it handles many constraints far faster than a plain CDT (DESIGN.md section 3).
// The one construction it makes, the intersection point of two crossing constraints,
// is replaced here (CdtPlus::intersect): the exact intersection of the two *input*
// segments, rounded once to the nearest double, so a crossing does not depend on the
// order of insertion or on earlier roundings. Guarantee kept: the point is inserted
// only where the four triangles it creates are counter-clockwise (exact orientation);
// otherwise the exact intersection of the crossing sub-edges is tried, and failing that
// the crossing snaps to the nearer end of the crossed sub-edge. The triangulation is
// therefore valid for any input, including the near-collinear overlapping lines of the
// GSHHG borders.
#define CGAL_NO_CDT_2_WARNING
#include "construct/cdt_build.hpp"

#include <cmath>
#include <limits>
#include <optional>

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_plus_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Gmpq.h>
#include <CGAL/Spatial_sort_traits_adapter_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/property_map.h>
#include <CGAL/spatial_sort.h>
#include <fmt/format.h>
#include <mpfr.h>

#include "core/error.hpp"
#include "core/ids.hpp"
#include "model/point_store.hpp"

namespace tnm {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_2;
struct VertexInfo {
  std::uint32_t id = kNone;
};
using Vb = CGAL::Triangulation_vertex_base_with_info_2<VertexInfo, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_intersections_tag>;
using CdtPlusBase = CGAL::Constrained_triangulation_plus_2<Cdt>;

// Correctly rounded (to nearest) conversion of an exact rational.
double round_nearest(const CGAL::Gmpq& q) {
  mpfr_t r;
  mpfr_init2(r, 53);
  mpfr_set_q(r, q.mpq(), MPFR_RNDN);
  const double d = mpfr_get_d(r, MPFR_RNDN);
  mpfr_clear(r);
  return d;
}

// Intersection of lines ab and cd, computed exactly and rounded once; none if parallel.
std::optional<Point> exact_line_intersection(const Point& a, const Point& b, const Point& c, const Point& d) {
  using Q = CGAL::Gmpq;
  const Q ax(a.x()), ay(a.y()), cx(c.x()), cy(c.y());
  const Q ux = Q(b.x()) - ax, uy = Q(b.y()) - ay;
  const Q vx = Q(d.x()) - cx, vy = Q(d.y()) - cy;
  const Q den = ux * vy - uy * vx;
  if (den == 0) return std::nullopt;
  const Q t = ((cx - ax) * vy - (cy - ay) * vx) / den;
  return Point(round_nearest(ax + t * ux), round_nearest(ay + t * uy));
}

class CdtPlus : public CdtPlusBase {
 public:
  std::uint64_t intersections = 0;
  std::uint64_t snapped = 0;

  // Called by CGAL when sub-constraint (vaa, vbb) being inserted properly crosses the
  // constrained edge (f, i). Returns the vertex where they now meet.
  Vertex_handle intersect(Face_handle f, int i, Vertex_handle vaa, Vertex_handle vbb) override {
    ++intersections;
    const Vertex_handle vcc = f->vertex(cw(i)), vdd = f->vertex(ccw(i));
    Vertex_handle va = vaa, vb = vbb, vc = vcc, vd = vdd;
    hierarchy.enclosing_constraint(vcc, vdd, vc, vd);
    hierarchy.enclosing_constraint(vaa, vbb, va, vb);
    const Vertex_handle e = f->vertex(i);
    const Vertex_handle g = this->mirror_vertex(f, i);
    const Point &pc = vcc->point(), &pd = vdd->point();
    // p may replace the edge (vcc, vdd) by four triangles: all must be counter-clockwise.
    auto fits = [&](const Point& p) {
      if (this->is_infinite(e) || this->is_infinite(g)) return false;
      return CGAL::orientation(e->point(), pd, p) == CGAL::LEFT_TURN &&
             CGAL::orientation(e->point(), p, pc) == CGAL::LEFT_TURN &&
             CGAL::orientation(g->point(), pc, p) == CGAL::LEFT_TURN &&
             CGAL::orientation(g->point(), p, pd) == CGAL::LEFT_TURN;
    };
    const std::optional<Point> from_input = exact_line_intersection(va->point(), vb->point(), vc->point(), vd->point());
    const std::optional<Point> from_sub = exact_line_intersection(vaa->point(), vbb->point(), pc, pd);
    for (const auto& cand : {from_input, from_sub}) {
      if (!cand) continue;
      if (*cand == pc) return vcc;
      if (*cand == pd) return vdd;
      if (fits(*cand)) return insert(*cand, CdtPlusBase::EDGE, f, i);
    }
    ++snapped;
    const Point p = from_sub ? *from_sub : CGAL::midpoint(pc, pd);
    return CGAL::compare_distance_to_point(p, pc, pd) == CGAL::LARGER ? vdd : vcc;
  }
};

}  // namespace

CdtResult build_cdt(WorkPoints& points, const NetworkParts& net) {
  CdtResult out;
  const std::uint32_t T = points.first_network;
  const std::uint32_t N = static_cast<std::uint32_t>(net.size());
  CdtPlus cdt;

  // Terrain samples in spatial (Hilbert) order, each located from the previous one.
  std::vector<Point> pts;
  pts.reserve(T);
  std::vector<std::size_t> order;  // the property map's key type
  order.reserve(T);
  for (std::uint32_t i = 0; i < T; ++i) {
    pts.emplace_back(points.xyz[i].x, points.xyz[i].y);
    if (points.flags[i] != 0) order.push_back(i);
  }
  using SortTraits = CGAL::Spatial_sort_traits_adapter_2<K, CGAL::Pointer_property_map<Point>::type>;
  CGAL::spatial_sort(order.begin(), order.end(), SortTraits(CGAL::make_property_map(pts)));
  CdtPlus::Face_handle hint;
  for (const std::size_t k : order) {
    const auto i = static_cast<std::uint32_t>(k);
    const CdtPlus::Vertex_handle v = cdt.insert(pts[i], hint);
    hint = v->face();
    std::uint32_t& id = v->info().id;
    if (id == kNone) {
      id = i;
    } else {  // exact duplicate: the first in input order stays
      points.flags[std::max(id, i)] = 0;
      id = std::min(id, i);
      ++out.duplicates;
    }
  }
  std::vector<Point>().swap(pts);

  // Network vertices, before any constraint, so each lands on a vertex of its own or
  // on the terrain sample (or earlier network vertex) at exactly the same place.
  out.network_vertex.resize(N);
  std::vector<CdtPlus::Vertex_handle> handle(N);
  for (std::uint32_t g = 0; g < N; ++g) {
    const CdtPlus::Vertex_handle v = cdt.insert(Point(net.xyz[g].x, net.xyz[g].y), hint);
    hint = v->face();
    if (v->info().id == kNone) {
      v->info().id = T + g;
      points.flags[T + g] = kPointNetwork;
    }
    out.network_vertex[g] = v->info().id;
    handle[g] = v;
  }
  if (cdt.dimension() < 2)
    throw InputError(fmt::format("terrain: the {} samples and {} network vertices are collinear "
                                 "(fewer than 3 non-collinear points), nothing to triangulate",
                                 order.size(), N));

  // Constraints, one polyline per part, in part order.
  std::vector<CdtPlus::Constraint_id> cids(net.parts.size());
  std::vector<Point> poly;
  for (std::size_t c = 0; c < net.parts.size(); ++c) {
    const NetworkPart& part = net.parts[c];
    poly.clear();
    for (std::uint32_t g = part.begin; g < part.end; ++g) poly.push_back(handle[g]->point());
    cids[c] = cdt.insert_constraint(poly.begin(), poly.end(), part.closed);
  }
  out.intersections = cdt.intersections;
  out.intersections_snapped = cdt.snapped;

  // Read the constraints back: Steiner vertices get ids in constraint order.
  points.first_steiner = T + N;
  std::uint32_t next_steiner = T + N;
  out.chains.resize(net.parts.size());
  std::vector<std::uint32_t> expected;
  for (std::size_t c = 0; c < net.parts.size(); ++c) {
    if (cids[c] == CdtPlus::Constraint_id()) continue;
    const NetworkPart& part = net.parts[c];
    expected.clear();
    for (std::uint32_t g = part.begin; g < part.end; ++g)
      if (expected.empty() || handle[expected.back()] != handle[g]) expected.push_back(g);
    if (part.closed && expected.size() > 1 && handle[expected.front()] != handle[expected.back()])
      expected.push_back(expected.front());
    std::size_t j = 0;
    auto& chain = out.chains[c];
    for (auto it = cdt.vertices_in_constraint_begin(cids[c]); it != cdt.vertices_in_constraint_end(cids[c]); ++it) {
      const CdtPlus::Vertex_handle v = *it;
      if (v->info().id == kNone) {
        v->info().id = next_steiner++;
        out.steiner.push_back({v->point().x(), v->point().y()});
        points.xyz.push_back({v->point().x(), v->point().y(), std::numeric_limits<double>::quiet_NaN()});
        points.flags.push_back(kPointNetwork);
      }
      ChainEntry entry{v->info().id, kNone};
      if (it.input()) {
        if (j >= expected.size() || handle[expected[j]] != v)
          throw RuntimeError(fmt::format("construct: constraint of feature {} part {} lost track of its input vertices",
                                         part.fid, part.part));
        entry.input = expected[j++];
      }
      chain.push_back(entry);
    }
    if (j != expected.size())
      throw RuntimeError(fmt::format("construct: constraint of feature {} part {}: {} of {} input vertices found",
                                     part.fid, part.part, j, expected.size()));
  }

  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v)
    if (v->info().id == kNone)
      throw RuntimeError(fmt::format("construct: vertex ({}, {}) created outside any constraint",
                                     v->point().x(), v->point().y()));
  out.triangles.reserve(cdt.number_of_faces());
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
    out.triangles.push_back({f->vertex(0)->info().id, f->vertex(1)->info().id, f->vertex(2)->info().id});
  return out;
}

}  // namespace tnm
