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
// otherwise the exact intersection of the crossing sub-edges is tried, then the doubles
// a few units in the last place around them, nearest first (a vertex within a rounding
// of the crossed edge leaves a sliver no rounded point fits in, but one a rounding to
// the other side of the edge does), and failing all that the crossing snaps to the
// nearer end of the crossed sub-edge. The triangulation is therefore valid for any
// input, including the near-collinear overlapping lines of the GSHHG borders.
#define CGAL_NO_CDT_2_WARNING
#include "construct/cdt_build.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <tuple>
#include <vector>

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_plus_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Gmpq.h>
#include <CGAL/Spatial_sort_traits_adapter_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/property_map.h>
#include <CGAL/spatial_sort.h>
#include <fmt/format.h>
#include <mpfr.h>
#include <spdlog/spdlog.h>

#include "construct/point_grid.hpp"
#include "core/error.hpp"
#include "core/ids.hpp"
#include "core/timer.hpp"
#include "model/point_store.hpp"

namespace tnm {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_2;
struct VertexInfo {
  std::uint32_t id = kNone;
};
using Vb = CGAL::Triangulation_vertex_base_with_info_2<VertexInfo, K>;
struct FaceInfo {
  bool visited = false;  // the raster route's walk over the complex region
};
using Fbb = CGAL::Triangulation_face_base_with_info_2<FaceInfo, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K, Fbb>;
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

struct WallCrossed {};

// Doubles within kReach units in the last place of p along each axis (p itself not),
// nearest to p first; ties in (dx, dy) order, so the choice is deterministic.
std::vector<Point> nearby_doubles(const Point& p) {
  constexpr int kReach = 3;
  const auto step = [](double v, int k) {
    const double to =
        k < 0 ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
    for (int s = 0; s < std::abs(k); ++s) v = std::nextafter(v, to);
    return v;
  };
  struct Candidate {
    double d2;
    int dx, dy;
    Point q;
  };
  std::vector<Candidate> c;
  for (int dx = -kReach; dx <= kReach; ++dx)
    for (int dy = -kReach; dy <= kReach; ++dy) {
      if (dx == 0 && dy == 0) continue;
      const double x = step(p.x(), dx), y = step(p.y(), dy);
      c.push_back({(x - p.x()) * (x - p.x()) + (y - p.y()) * (y - p.y()), dx, dy, Point(x, y)});
    }
  std::sort(c.begin(), c.end(), [](const Candidate& a, const Candidate& b) {
    return std::tie(a.d2, a.dx, a.dy) < std::tie(b.d2, b.dx, b.dy);
  });
  std::vector<Point> out;
  out.reserve(c.size());
  for (const Candidate& k : c) out.push_back(k.q);
  return out;
}

class CdtPlus : public CdtPlusBase {
 public:
  std::uint64_t intersections = 0;
  std::uint64_t snapped = 0;
  double snap_max = 0;  // the farthest a crossing was moved (m), and where it was
  Vec2 snap_at;

  // Called by CGAL when sub-constraint (vaa, vbb) being inserted properly crosses the
  // constrained edge (f, i). Returns the vertex where they now meet.
  Vertex_handle intersect(Face_handle f, int i, Vertex_handle vaa, Vertex_handle vbb) override {
    ++intersections;
    const Vertex_handle vcc = f->vertex(cw(i)), vdd = f->vertex(ccw(i));
    Vertex_handle va = vaa, vb = vbb, vc = vcc, vd = vdd;
    // The raster route's walls are constrained edges outside the hierarchy; no network
    // constraint may cross one (they only border cells no network comes near).
    if (!hierarchy.enclosing_constraint(vcc, vdd, vc, vd)) throw WallCrossed();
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
    // Both constraints then pass a few units in the last place off their lines.
    for (const auto& cand : {from_input, from_sub}) {
      if (!cand) continue;
      for (const Point& q : nearby_doubles(*cand))
        if (q != pc && q != pd && fits(q)) return insert(q, CdtPlusBase::EDGE, f, i);
    }
    ++snapped;
    const Point p = from_sub ? *from_sub : CGAL::midpoint(pc, pd);
    const Vertex_handle to = CGAL::compare_distance_to_point(p, pc, pd) == CGAL::LARGER ? vdd : vcc;
    const double moved = std::sqrt(CGAL::to_double(CGAL::squared_distance(p, to->point())));
    if (moved > snap_max) {
      snap_max = moved;
      snap_at = {CGAL::to_double(p.x()), CGAL::to_double(p.y())};
    }
    return to;
  }
};

using Vertex_handle = CdtPlus::Vertex_handle;
using Face_handle = CdtPlus::Face_handle;

// Inserts the terrain samples `which` in spatial (Hilbert) order, each located from
// the previous one. An exact duplicate keeps the lowest index; the other gets flags 0.
void insert_samples(CdtPlus& cdt, WorkPoints& points, const std::vector<std::uint32_t>& which, Face_handle& hint,
                    CdtResult& out, std::vector<std::pair<std::uint32_t, Vertex_handle>>* handle_of_sample) {
  using Entry = std::pair<Point, std::uint32_t>;
  std::vector<Entry> pts;
  pts.reserve(which.size());
  for (const std::uint32_t i : which) pts.emplace_back(Point(points.xyz[i].x, points.xyz[i].y), i);
  using SortTraits = CGAL::Spatial_sort_traits_adapter_2<K, CGAL::First_of_pair_property_map<Entry>>;
  CGAL::spatial_sort(pts.begin(), pts.end(), SortTraits());
  for (const auto& [p, i] : pts) {
    const Vertex_handle v = cdt.insert(p, hint);
    hint = v->face();
    if (handle_of_sample) handle_of_sample->emplace_back(i, v);
    std::uint32_t& id = v->info().id;
    if (id == kNone) {
      id = i;
    } else {  // exact duplicate: a fixed point stays, else the first in input order
      const bool fixed_id = (points.flags[id] & kFixedPointFlags) != 0;
      const bool fixed_i = (points.flags[i] & kFixedPointFlags) != 0;
      const std::uint32_t keep = fixed_id != fixed_i ? (fixed_id ? id : i) : std::min(id, i);
      const std::uint32_t drop = keep == id ? i : id;
      points.flags[keep] |= points.flags[drop] & kFixedPointFlags;
      points.flags[drop] = 0;
      id = keep;
      ++out.duplicates;
    }
  }
}

// Network vertices go in before any network constraint, so each lands on a vertex of
// its own or on the terrain sample (or earlier network vertex) at the same place.
std::vector<Vertex_handle> insert_network_vertices(CdtPlus& cdt, WorkPoints& points, const NetworkParts& net,
                                                   Face_handle& hint, CdtResult& out) {
  const std::uint32_t T = points.first_network;
  const auto N = static_cast<std::uint32_t>(net.size());
  out.network_vertex.resize(N);
  std::vector<Vertex_handle> handle(N);
  for (std::uint32_t g = 0; g < N; ++g) {
    const Vertex_handle v = cdt.insert(Point(net.xyz[g].x, net.xyz[g].y), hint);
    hint = v->face();
    if (v->info().id == kNone) {
      v->info().id = T + g;
      points.flags[T + g] = kPointNetwork;
    }
    out.network_vertex[g] = v->info().id;
    handle[g] = v;
  }
  return handle;
}

// One polyline constraint per part, in part order; then the parts are read back with
// their Steiner vertices, which get pre ids in constraint order.
void insert_and_read_constraints(CdtPlus& cdt, WorkPoints& points, const NetworkParts& net,
                                 const std::vector<Vertex_handle>& handle, CdtResult& out) {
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
  out.snap_max = cdt.snap_max;
  out.snap_at = cdt.snap_at;

  points.first_steiner = points.first_network + static_cast<std::uint32_t>(net.size());
  auto next_steiner = static_cast<std::uint32_t>(points.xyz.size());
  out.chains.assign(net.parts.size(), {});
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
      const Vertex_handle v = *it;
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
}

void require_2d(const CdtPlus& cdt, std::size_t samples, std::size_t network) {
  if (cdt.dimension() < 2)
    throw InputError(fmt::format("terrain: the {} samples and {} network vertices are collinear "
                                 "(fewer than 3 non-collinear points), nothing to triangulate",
                                 samples, network));
}

// ---- the raster route --------------------------------------------------------------
//
// A DEM's posts are already a triangulation: each grid cell splits into two triangles
// along its Delaunay diagonal. Only the cells a network comes near, cells with a
// missing (nodata, snapped or dropped) post, non-convex cells and the outer ring of
// cells go to CGAL, together with the network; the edges between those "complex" cells
// and the plain ones are constraints of that CDT, so the faces it makes inside the
// complex region (found by a walk from those edges) meet the plain cells edge to edge.
// The result is a valid constrained triangulation with the same vertices and
// constraints as the full route, Delaunay inside the plain cells and constrained
// Delaunay inside the complex region. It is checked (every vertex used, Euler count of
// a triangulated convex hull) and the full route runs instead if the check fails.

std::optional<CdtResult> build_cdt_raster(WorkPoints& points, const NetworkParts& net, const TerrainSamples& raster) {
  const int cols = raster.grid_cols, rows = raster.grid_rows;
  const std::uint32_t T = points.first_network;
  const int ccols = cols - 1, crows = rows - 1;
  auto post = [&](int c, int r) -> std::uint32_t {  // a kept post's sample index, or kNone
    const std::uint32_t i = raster.post_index[static_cast<std::size_t>(r) * cols + c];
    return i != kNone && i < T && points.flags[i] != 0 ? i : kNone;
  };
  auto any_post = [&](int c, int r) -> std::uint32_t {  // with coordinates, kept or not
    const std::uint32_t i = raster.post_index[static_cast<std::size_t>(r) * cols + c];
    return i < T ? i : kNone;
  };
  auto pt = [&](std::uint32_t i) { return Point(points.xyz[i].x, points.xyz[i].y); };
  Timer timer;
  std::array<double, 6> lap{};
  auto mark = [&](int k) { lap[k] = timer.seconds(); };

  // Plain cells: four kept posts, strictly convex with the grid's orientation (the
  // raster's row order makes it either; a cell turned the other way is a fold), not on
  // the outer ring (quad() below: a plain cell's corners counter-clockwise).
  std::vector<std::uint8_t> complex(static_cast<std::size_t>(ccols) * crows, 1);
  std::vector<std::int8_t> turn(complex.size(), 0);
  double extent = 0;  // largest cell bounding box side
  for (int r = 0; r < crows; ++r)
    for (int c = 0; c < ccols; ++c) {
      const std::array<std::uint32_t, 4> q{any_post(c, r), any_post(c + 1, r), any_post(c + 1, r + 1),
                                           any_post(c, r + 1)};
      if (q[0] == kNone || q[1] == kNone || q[2] == kNone || q[3] == kNone) continue;
      Box2 b;
      for (const std::uint32_t i : q) b.expand(points.xyz[i].x, points.xyz[i].y);
      extent = std::max({extent, b.width(), b.height()});
      if (r == 0 || c == 0 || r == crows - 1 || c == ccols - 1) continue;
      if (post(c, r) == kNone || post(c + 1, r) == kNone || post(c + 1, r + 1) == kNone || post(c, r + 1) == kNone)
        continue;
      const Point p0 = pt(q[0]), p1 = pt(q[1]), p2 = pt(q[2]), p3 = pt(q[3]);
      const auto o = CGAL::orientation(p0, p1, p2);
      if (o == CGAL::COLLINEAR || CGAL::orientation(p0, p2, p3) != o || CGAL::orientation(p0, p1, p3) != o ||
          CGAL::orientation(p1, p2, p3) != o)
        continue;
      turn[static_cast<std::size_t>(r) * ccols + c] = o == CGAL::LEFT_TURN ? 1 : -1;
    }
  std::int8_t grid_turn = 1;
  {
    std::int64_t balance = 0;
    for (const std::int8_t t : turn) balance += t;
    grid_turn = balance >= 0 ? 1 : -1;
    for (std::size_t cell = 0; cell < complex.size(); ++cell) complex[cell] = turn[cell] != grid_turn;
  }
  std::vector<std::int8_t>().swap(turn);
  // A plain cell's corners counter-clockwise: all plain cells turn the grid's way.
  auto quad = [&](std::size_t cell) {
    const int c = static_cast<int>(cell % ccols), r = static_cast<int>(cell / ccols);
    const std::array<std::uint32_t, 4> q{any_post(c, r), any_post(c + 1, r), any_post(c + 1, r + 1),
                                         any_post(c, r + 1)};
    return grid_turn > 0 ? q : std::array<std::uint32_t, 4>{q[0], q[3], q[2], q[1]};
  };
  mark(0);
  // Cells a network segment may touch: every cell whose box meets a piece of the
  // segment has all its corners within the piece's box grown by the largest cell side.
  std::vector<std::uint32_t> extra;
  {
    std::vector<std::uint32_t> grid_pos(T, kNone);  // sample -> r * cols + c
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c)
        if (const std::uint32_t i = any_post(c, r); i != kNone) grid_pos[i] = static_cast<std::uint32_t>(r * cols + c);
    const PointGrid grid(std::span<const Vec3>(points.xyz.data(), T), std::max(extent, 1e-9));
    auto mark_around = [&](std::uint32_t i) {
      if (grid_pos[i] == kNone) return;
      const int c = static_cast<int>(grid_pos[i] % cols), r = static_cast<int>(grid_pos[i] / cols);
      for (int dr = -1; dr <= 0; ++dr)
        for (int dc = -1; dc <= 0; ++dc) {
          const int cc = c + dc, rr = r + dr;
          if (cc >= 0 && rr >= 0 && cc < ccols && rr < crows) complex[static_cast<std::size_t>(rr) * ccols + cc] = 1;
        }
    };
    auto segment = [&](Vec2 a, Vec2 b) {
      const double len = std::hypot(b.x - a.x, b.y - a.y);
      const int steps = std::max(1, static_cast<int>(std::ceil(len / std::max(extent, 1e-9))));
      for (int s = 0; s < steps; ++s) {
        const double t0 = static_cast<double>(s) / steps, t1 = static_cast<double>(s + 1) / steps;
        Box2 piece;
        piece.expand(a.x + t0 * (b.x - a.x), a.y + t0 * (b.y - a.y));
        piece.expand(a.x + t1 * (b.x - a.x), a.y + t1 * (b.y - a.y));
        grid.for_each_in_box(piece.inflated(extent * (1 + 1e-6) + 1e-9), mark_around);
      }
    };
    for (const NetworkPart& part : net.parts) {
      for (std::uint32_t v = part.begin; v + 1 < part.end; ++v) segment(net.xyz[v].xy(), net.xyz[v + 1].xy());
      if (part.closed) segment(net.xyz[part.end - 1].xy(), net.xyz[part.begin].xy());
    }
    // Samples that are no post (a tile's border points, appended after its posts) go
    // to CGAL, and every cell that contains or touches one is complex.
    for (std::uint32_t i = 0; i < T; ++i) {
      if (grid_pos[i] != kNone || points.flags[i] == 0) continue;
      extra.push_back(i);
      const Vec2 p = points.xyz[i].xy();
      segment(p, p);
    }
  }

  mark(1);
  // CGAL: the kept corners of complex cells, the extra samples, the network, the
  // complex/plain edges.
  std::vector<std::uint32_t> corners = std::move(extra);
  {
    std::vector<std::uint8_t> taken(T, 0);
    for (int r = 0; r < crows; ++r)
      for (int c = 0; c < ccols; ++c) {
        if (!complex[static_cast<std::size_t>(r) * ccols + c]) continue;
        for (const auto& [dc, dr] : {std::pair{0, 0}, {1, 0}, {1, 1}, {0, 1}})
          if (const std::uint32_t i = post(c + dc, r + dr); i != kNone && !taken[i]) {
            taken[i] = 1;
            corners.push_back(i);
          }
      }
  }
  CdtResult out;
  CdtPlus cdt;
  Face_handle hint;
  std::vector<std::pair<std::uint32_t, Vertex_handle>> handle_of_sample;  // sorted by sample
  handle_of_sample.reserve(corners.size());
  const std::size_t n_corners = corners.size();
  insert_samples(cdt, points, corners, hint, out, &handle_of_sample);
  std::vector<std::uint32_t>().swap(corners);
  std::sort(handle_of_sample.begin(), handle_of_sample.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  auto handle_of = [&](std::uint32_t i) {
    const auto it = std::lower_bound(handle_of_sample.begin(), handle_of_sample.end(), i,
                                     [](const auto& e, std::uint32_t k) { return e.first < k; });
    return it != handle_of_sample.end() && it->first == i ? it->second : Vertex_handle();
  };
  const std::vector<Vertex_handle> handle = insert_network_vertices(cdt, points, net, hint, out);
  require_2d(cdt, n_corners, net.size());
  // Complex/plain edges, each with the plain cell's centre to tell the sides apart.
  struct Wall {
    Vertex_handle a, b;
    Point plain_side;
  };
  std::vector<Wall> walls;
  std::vector<std::uint64_t> wall_keys;
  for (int r = 1; r < crows - 1; ++r)
    for (int c = 1; c < ccols - 1; ++c) {
      const std::size_t cell = static_cast<std::size_t>(r) * ccols + c;
      if (complex[cell]) continue;
      const auto q = quad(cell);
      const Point centre = CGAL::centroid(pt(q[0]), pt(q[1]), pt(q[2]), pt(q[3]));
      // Edge (c,r)-(c+1,r) borders row r-1, and so on round the cell.
      const std::array<std::pair<int, int>, 4> nb{std::pair{c, r - 1}, {c + 1, r}, {c, r + 1}, {c - 1, r}};
      const std::array<std::pair<std::uint32_t, std::uint32_t>, 4> edges{
          std::pair{any_post(c, r), any_post(c + 1, r)}, {any_post(c + 1, r), any_post(c + 1, r + 1)},
          {any_post(c + 1, r + 1), any_post(c, r + 1)}, {any_post(c, r + 1), any_post(c, r)}};
      for (int e = 0; e < 4; ++e) {
        if (!complex[static_cast<std::size_t>(nb[e].second) * ccols + nb[e].first]) continue;
        // Both ends are corners of the complex neighbour, so they are in the CDT.
        const Vertex_handle a = handle_of(edges[e].first), b = handle_of(edges[e].second);
        if (a == Vertex_handle() || b == Vertex_handle()) return std::nullopt;
        walls.push_back({a, b, centre});
        const std::uint32_t ia = a->info().id, ib = b->info().id;
        wall_keys.push_back((static_cast<std::uint64_t>(std::min(ia, ib)) << 32) | std::max(ia, ib));
      }
    }
  try {
    // Straight into the CDT, not the polyline hierarchy: walls are only fences for
    // the walk below, and the hierarchy's bookkeeping would cost more than all else.
    // A wall crossing a wall or a network (a folded grid) hands over to the full route.
    for (const Wall& w : walls) static_cast<Cdt&>(cdt).insert_constraint(w.a, w.b);
    mark(2);
    std::sort(wall_keys.begin(), wall_keys.end());
    insert_and_read_constraints(cdt, points, net, handle, out);
  } catch (const WallCrossed&) {
    return std::nullopt;
  }
  mark(3);

  // The complex region's faces: a walk from the complex side of every wall that
  // crosses any edge but a wall. Without plain cells it is every finite face.
  auto is_wall = [&](Face_handle f, int i) {
    const std::uint32_t a = f->vertex(CdtPlus::cw(i))->info().id, b = f->vertex(CdtPlus::ccw(i))->info().id;
    return std::binary_search(wall_keys.begin(), wall_keys.end(),
                              (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b));
  };
  std::vector<Face_handle> stack;
  std::size_t faces_out = 0;
  const auto plain_cells = static_cast<std::size_t>(std::count(complex.begin(), complex.end(), 0));
  out.triangles.reserve(2 * plain_cells + cdt.number_of_faces());
  auto take = [&](Face_handle f) {
    if (cdt.is_infinite(f) || f->info().visited) return;
    f->info().visited = true;
    stack.push_back(f);
  };
  if (walls.empty()) {
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) take(f);
  } else {
    for (const Wall& w : walls) {
      Face_handle f;
      int i = 0;
      if (!cdt.is_edge(w.a, w.b, f, i)) return std::nullopt;  // a wall was split: cannot happen
      const auto side_plain = CGAL::orientation(w.a->point(), w.b->point(), w.plain_side);
      const auto side_f = CGAL::orientation(w.a->point(), w.b->point(), f->vertex(i)->point());
      take(side_f == side_plain ? f->neighbor(i) : f);
    }
  }
  std::vector<std::uint8_t> used(points.xyz.size(), 0);
  while (!stack.empty()) {
    const Face_handle f = stack.back();
    stack.pop_back();
    out.triangles.push_back({f->vertex(0)->info().id, f->vertex(1)->info().id, f->vertex(2)->info().id});
    for (int k = 0; k < 3; ++k) used[f->vertex(k)->info().id] = 1;
    ++faces_out;
    for (int k = 0; k < 3; ++k)
      if (!is_wall(f, k)) take(f->neighbor(k));
  }
  mark(4);
  // The plain cells, split along their Delaunay diagonal (cocircular: the first one).
  std::size_t plain_vertices = 0;
  {
    std::vector<std::uint8_t> seen(T, 0);
    for (std::size_t cell = 0; cell < complex.size(); ++cell) {
      if (complex[cell]) continue;
      const auto q = quad(cell);
      for (const std::uint32_t i : q) {
        if (points.flags[i] == 0) return std::nullopt;  // dropped as a duplicate meanwhile
        if (!used[i] && !seen[i]) ++plain_vertices;
        seen[i] = 1;
      }
      if (CGAL::side_of_oriented_circle(pt(q[0]), pt(q[1]), pt(q[2]), pt(q[3])) == CGAL::ON_POSITIVE_SIDE) {
        out.triangles.push_back({q[0], q[1], q[3]});
        out.triangles.push_back({q[1], q[2], q[3]});
      } else {
        out.triangles.push_back({q[0], q[1], q[2]});
        out.triangles.push_back({q[0], q[2], q[3]});
      }
    }
    // Every kept sample is a vertex: of a complex face or of a plain cell.
    for (std::uint32_t i = 0; i < T; ++i)
      if (points.flags[i] != 0 && !used[i] && !seen[i]) return std::nullopt;
  }
  // Check: every CGAL vertex in some complex face, and F = 2V - h - 2 for the whole.
  std::size_t hull = 0;
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) hull += cdt.is_infinite(f);
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v)
    if (!used[v->info().id]) return std::nullopt;
  const std::size_t V = cdt.number_of_vertices() + plain_vertices;
  if (out.triangles.size() + hull + 2 != 2 * V) return std::nullopt;
  // ... and the triangles cover the hull once: their areas add up to its area.
  auto cross = [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    return (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
  };
  double area = 0, hull_area = 0;
  for (const auto& t : out.triangles) area += cross(points.xyz[t[0]], points.xyz[t[1]], points.xyz[t[2]]);
  const Vec3 origin = points.xyz[cdt.finite_vertices_begin()->info().id];
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) {
    if (!cdt.is_infinite(f)) continue;
    const int k = f->index(cdt.infinite_vertex());
    // The hull edge seen from the infinite face runs clockwise round the hull.
    hull_area -= cross(origin, points.xyz[f->vertex(CdtPlus::ccw(k))->info().id],
                       points.xyz[f->vertex(CdtPlus::cw(k))->info().id]);
  }
  if (!(std::abs(area - hull_area) <= 1e-9 * std::abs(hull_area))) return std::nullopt;
  mark(5);
  out.raster_route = true;
  spdlog::debug("construct: raster route, {} of {} cells plain, {} points in the CDT; cells {:.3f} s, near "
                "networks {:.3f}, points and walls {:.3f}, constraints {:.3f}, walk {:.3f}, plain {:.3f}",
                plain_cells, complex.size(), cdt.number_of_vertices(), lap[0],
                lap[1] - lap[0], lap[2] - lap[1], lap[3] - lap[2], lap[4] - lap[3], lap[5] - lap[4]);
  return out;
}

CdtResult build_cdt_full(WorkPoints& points, const NetworkParts& net) {
  CdtResult out;
  CdtPlus cdt;
  Face_handle hint;
  std::vector<std::uint32_t> which;
  which.reserve(points.first_network);
  for (std::uint32_t i = 0; i < points.first_network; ++i)
    if (points.flags[i] != 0) which.push_back(i);
  const std::size_t n = which.size();
  insert_samples(cdt, points, which, hint, out, nullptr);
  std::vector<std::uint32_t>().swap(which);
  const std::vector<Vertex_handle> handle = insert_network_vertices(cdt, points, net, hint, out);
  require_2d(cdt, n, net.size());
  insert_and_read_constraints(cdt, points, net, handle, out);
  out.triangles.reserve(cdt.number_of_faces());
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
    out.triangles.push_back({f->vertex(0)->info().id, f->vertex(1)->info().id, f->vertex(2)->info().id});
  return out;
}

}  // namespace

CdtResult build_cdt(WorkPoints& points, const NetworkParts& net, const TerrainSamples* raster) {
  if (raster && raster->grid_cols >= 4 && raster->grid_rows >= 4 &&
      raster->post_index.size() == static_cast<std::size_t>(raster->grid_cols) * raster->grid_rows) {
    // The raster route changes points (duplicates, network and Steiner vertices):
    // restore them if it has to hand over to the full route.
    const std::vector<std::uint8_t> flags = points.flags;
    const std::size_t size = points.xyz.size();
    if (std::optional<CdtResult> r = build_cdt_raster(points, net, *raster)) return std::move(*r);
    spdlog::debug("construct: raster route failed its check, using the full CDT");
    points.flags = flags;
    points.xyz.resize(size);
  }
  return build_cdt_full(points, net);
}

}  // namespace tnm
