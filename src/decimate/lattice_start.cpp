// Bulk start of a raster's first level (lattice_start.hpp).
//
// On a DEM almost every post goes in the first level: of a 4M-post 10 m fractal, 99.4 %
// at 1 m. Removing them one greedy collapse at a time (a queue pop, a lower bound per
// neighbour, an exact check, a rewrite of the star) is most of a tile's time. The plain
// part of the grid is instead coarsened at once to a right-triangle triangulation
// (the bintree of Lindstrom et al., "Real-Time, Continuous Level of Detail Rendering of
// Height Fields", SIGGRAPH 1996, as Evans, Kirkpatrick and Townsend's right-triangulated
// irregular network): each square block of kBlock cells is split along a diagonal, and
// each triangle in turn at the midpoint of its hypotenuse, down to the half-cells. With
// each cell split along its "union jack" diagonal, the half-cells are that tree's leaves.
//
// Every post but the block corners is the midpoint of one hypotenuse, shared by the two
// triangles of its diamond. value[m] bounds the error of both triangles against their
// posts and is at least the value of their children's diamonds; a triangle stays whole
// iff the value at its midpoint is within select_eps. Both triangles of a diamond then
// split together, and a split diamond splits its parents: the result is conforming (no
// T-junctions), as in Lindstrom et al. and Pajarola's restricted quadtrees. A triangle's
// value is d + max(child values), d the deviation of the midpoint from the triangle's
// plane (the two planes differ by a linear function that is 0 at the shared corners and
// d at the midpoint, so this bounds every post), or the exact maximum over its posts
// where that bound is too loose.
//
// Only posts whose cells the mesh splits into two plain triangles (no flags, no other
// vertex) and that are neither locked, on a link, on the outline nor on the lattice's
// edge may leave: a triangle with any other post in it has value infinity. Every
// removed post then becomes a sample of the coarse triangle that holds it, checked
// exactly (orientation predicates, its vertical error within eps): the certificate
// run_level keeps is the same as after collapses. A triangle that fails the check (a
// warped grid: a post outside its triangle, or a thin triangle) is split and the
// extraction repeated. Cells the bintree leaves at full resolution keep their own two
// triangles; a half-cell next to a coarse triangle takes the union-jack diagonal.
#include "decimate/lattice_start.hpp"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <vector>

#include "core/error.hpp"
#include "decimate/fast_predicates.hpp"

namespace tnm {
namespace {

// The largest triangle is half a block of kBlock x kBlock cells. Larger ones would
// rarely fit within a fraction of eps on real terrain; flat ground beyond a block is
// left to the greedy collapses.
constexpr int kBlock = 64;
constexpr float kInfF = std::numeric_limits<float>::infinity();
// Extraction rounds: a failed triangle is split and the extraction repeated.
constexpr int kRounds = 6;

struct P {
  int x, y;  // lattice column and row
};
P mid(P a, P b) { return {(a.x + b.x) / 2, (a.y + b.y) / 2}; }

// A bintree triangle: hypotenuse a-b, apex c, (a, b, c) counter-clockwise in lattice
// coordinates. Its children are (c, a, m) and (b, c, m), m the hypotenuse's midpoint.
struct Tri {
  P a, b, c;
};

bool is_half_cell(const Tri& t) { return std::abs(t.a.x - t.b.x) == 1 && std::abs(t.a.y - t.b.y) == 1; }

// Calls f(x, y) for every post of the closed lattice triangle t (its edges are
// axis-parallel or diagonal, so each row's span is exact in integers) until f returns
// false.
template <class F>
bool for_each_post(const Tri& t, F&& f) {
  const P v[3] = {t.a, t.b, t.c};
  const int y0 = std::min({t.a.y, t.b.y, t.c.y}), y1 = std::max({t.a.y, t.b.y, t.c.y});
  for (int y = y0; y <= y1; ++y) {
    int xl = INT_MAX, xr = INT_MIN;
    for (int i = 0; i < 3; ++i) {
      const P p = v[i], q = v[(i + 1) % 3];
      if (y < std::min(p.y, q.y) || y > std::max(p.y, q.y)) continue;
      if (p.y == q.y) {
        xl = std::min({xl, p.x, q.x});
        xr = std::max({xr, p.x, q.x});
        continue;
      }
      const int x = p.x + (y - p.y) * (q.x - p.x) / (q.y - p.y);
      xl = std::min(xl, x);
      xr = std::max(xr, x);
    }
    for (int x = xl; x <= xr; ++x)
      if (!f(x, y)) return false;
  }
  return true;
}

// The two triangles of the diagonal diamond centred at (x, y) (both odd multiples of
// s): the square of side 2s around it, split along the diagonal through its corner
// whose coordinates are odd multiples of 2s (the diagonal through its parent's centre).
void diagonal_diamond(int x, int y, int s, Tri* t1, Tri* t2) {
  const int px = ((x + s) / (2 * s)) % 2 == 1 ? x + s : x - s;
  const int py = ((y + s) / (2 * s)) % 2 == 1 ? y + s : y - s;
  const P p{px, py}, q{2 * x - px, 2 * y - py}, a1{px, q.y}, a2{q.x, py};
  const long cross = static_cast<long>(q.x - p.x) * (a1.y - p.y) - static_cast<long>(q.y - p.y) * (a1.x - p.x);
  *t1 = {p, q, cross > 0 ? a1 : a2};
  *t2 = {q, p, cross > 0 ? a2 : a1};
}

}  // namespace

LatticeStart lattice_start(const Mesh& finest, std::span<const Vec3> points, const LatticeVertices& lattice,
                           std::span<const std::uint8_t> keep, double select_eps, double eps) {
  LatticeStart out;
  const int C = lattice.cols, R = lattice.rows;
  const std::size_t n = points.size();
  if (lattice.empty() || C < 3 || R < 3 || lattice.vertex.size() != static_cast<std::size_t>(C) * R) return out;
  if (!(select_eps > 0) || !(eps >= select_eps) || keep.size() != n || finest.vertex_bound() > n) return out;
  const auto org = finest.origins();
  const auto twn = finest.twins();
  const auto flg = finest.all_flags();
  const std::size_t nt = finest.num_triangles();
  // Vertices of the mesh, and those on its outline.
  std::vector<std::uint8_t> in_mesh(n, 0);
  for (HalfEdgeId h = 0; h < org.size(); ++h) {
    in_mesh[org[h]] |= 1;
    if (twn[h] == kNone) in_mesh[org[h]] = in_mesh[org[Mesh::next(h)]] = 3;
  }
  auto at = [&](P p) { return static_cast<std::size_t>(p.y) * C + p.x; };
  auto inside = [&](P p) { return p.x >= 0 && p.y >= 0 && p.x < C && p.y < R; };
  auto vertex = [&](P p) { return lattice.vertex[at(p)]; };
  auto world = [&](P p) -> const Vec3& { return points[vertex(p)]; };

  // ---- which cells are plain, which posts may go ----
  std::vector<std::uint32_t> post_of(n, kNone);
  for (std::size_t p = 0; p < lattice.vertex.size(); ++p) {
    const VertexId v = lattice.vertex[p];
    if (v == kNone) continue;
    if (v >= n || post_of[v] != kNone) return out;  // not a map of this mesh's points
    post_of[v] = static_cast<std::uint32_t>(p);
  }
  const int CC = C - 1, CR = R - 1;
  // Cell (x, y) has corners 0 (x, y), 1 (x+1, y), 2 (x+1, y+1), 3 (x, y+1); bit k of
  // cell_halves: the mesh has the plain half-cell without corner k.
  std::vector<std::uint8_t> cell_halves(static_cast<std::size_t>(CC) * CR, 0);
  constexpr std::uint8_t kTwice = 0x10;
  // The cell of triangle t if it is a plain half-cell (its missing corner in *missing).
  auto half_cell_of = [&](std::size_t t, int* missing) -> std::size_t {
    P q[3];
    for (int k = 0; k < 3; ++k) {
      const HalfEdgeId h = static_cast<HalfEdgeId>(3 * t + k);
      const std::uint32_t p = post_of[org[h]];
      if (p == kNone || flg[h] != 0) return kNone;
      q[k] = {static_cast<int>(p % C), static_cast<int>(p / C)};
    }
    const int x0 = std::min({q[0].x, q[1].x, q[2].x}), y0 = std::min({q[0].y, q[1].y, q[2].y});
    if (std::max({q[0].x, q[1].x, q[2].x}) != x0 + 1 || std::max({q[0].y, q[1].y, q[2].y}) != y0 + 1) return kNone;
    int seen = 0;
    for (const P& p : q) {
      const int dx = p.x - x0, dy = p.y - y0;
      seen |= 1 << (dy == 0 ? dx : 3 - dx);  // (0,0) 0, (1,0) 1, (1,1) 2, (0,1) 3
    }
    for (int k = 0; k < 4; ++k)
      if (!(seen & (1 << k))) *missing = k;
    return static_cast<std::size_t>(y0) * CC + x0;
  };
  // Per triangle: its cell if it is a plain half-cell, else kNone.
  std::vector<std::uint32_t> tri_cell(nt, kNone);
  for (std::size_t t = 0; t < nt; ++t) {
    int missing = 0;
    const std::size_t cell = half_cell_of(t, &missing);
    if (cell == kNone) continue;
    tri_cell[t] = static_cast<std::uint32_t>(cell);
    if (cell_halves[cell] & (1 << missing)) cell_halves[cell] |= kTwice;
    cell_halves[cell] |= static_cast<std::uint8_t>(1 << missing);
  }
  std::vector<std::uint32_t>().swap(post_of);  // each array goes once done: they make the peak
  auto pure = [&](std::size_t cell) { return cell_halves[cell] == 0x5 || cell_halves[cell] == 0xa; };
  std::vector<std::uint8_t> special(static_cast<std::size_t>(C) * R, 0);
  for (int y = 0; y < R; ++y)
    for (int x = 0; x < C; ++x) {
      const VertexId v = vertex({x, y});
      bool s = x == 0 || y == 0 || x == C - 1 || y == R - 1 || v == kNone || in_mesh[v] != 1 || keep[v];
      for (int dy = -1; dy <= 0 && !s; ++dy)
        for (int dx = -1; dx <= 0 && !s; ++dx) s = !pure(static_cast<std::size_t>(y + dy) * CC + (x + dx));
      special[at({x, y})] = s;
    }
  std::size_t outline_before = 0;
  for (const HalfEdgeId t : twn) outline_before += t == kNone;
  // The lattice's handedness in the working plane, from the first plain cell.
  int hand = 0;
  for (std::size_t cell = 0; cell < cell_halves.size() && hand == 0; ++cell)
    if (pure(cell)) {
      const P o{static_cast<int>(cell % CC), static_cast<int>(cell / CC)};
      hand = orient2d_filtered(world(o), world({o.x + 1, o.y}), world({o.x, o.y + 1}));
    }
  if (hand == 0) return out;

  // ---- diamond values, finest to coarsest ----
  std::vector<float> value(static_cast<std::size_t>(C) * R, 0.0f);
  auto val = [&](P m) { return inside(m) ? value[at(m)] : kInfF; };
  auto tri_value = [&](const Tri& t, bool finest) -> float {
    if (!inside(t.a) || !inside(t.b) || !inside(t.c)) return kInfF;
    const P m = mid(t.a, t.b);
    float vc = 0;
    if (finest)
      vc = special[at(t.a)] || special[at(t.b)] || special[at(t.c)] || special[at(m)] ? kInfF : 0.0f;
    else
      vc = std::max(val(mid(t.c, t.a)), val(mid(t.b, t.c)));
    if (!(vc <= select_eps)) return vc;
    const Vec3 &A = world(t.a), &B = world(t.b), &Cw = world(t.c), &M = world(m);
    const Plane pl = plane_through(A, B, Cw);
    if (!std::isfinite(pl.a) || !std::isfinite(pl.b)) return kInfF;
    const double bound = plane_error(A, pl, M.x, M.y, M.z) + vc;
    if (bound <= select_eps) return static_cast<float>(bound);
    double worst = 0;
    for_each_post(t, [&](int x, int y) {
      const Vec3& q = world({x, y});
      worst = std::max(worst, plane_error(A, pl, q.x, q.y, q.z));
      return worst <= select_eps;
    });
    return worst <= select_eps ? std::max(static_cast<float>(worst), vc) : kInfF;
  };
  for (int s = 1; s <= kBlock / 2; s *= 2) {
    // Square diamonds: an axis-parallel hypotenuse of length 2s (one coordinate an odd
    // multiple of s, the other a multiple of 2s); their children are diagonal ones of
    // size s/2 (half-cells for s = 1).
    for (int y = 0; y < R; y += s)
      for (int x = 0; x < C; x += s) {
        const bool ox = (x / s) % 2 == 1, oy = (y / s) % 2 == 1;
        if (ox == oy) continue;
        const Tri t1 = ox ? Tri{{x - s, y}, {x + s, y}, {x, y + s}} : Tri{{x, y - s}, {x, y + s}, {x - s, y}};
        const Tri t2 = ox ? Tri{{x + s, y}, {x - s, y}, {x, y - s}} : Tri{{x, y + s}, {x, y - s}, {x + s, y}};
        value[at({x, y})] = std::max(tri_value(t1, s == 1), tri_value(t2, s == 1));
      }
    // Diagonal diamonds: both coordinates odd multiples of s; children square ones of size s.
    for (int y = s; y < R; y += 2 * s)
      for (int x = s; x < C; x += 2 * s) {
        Tri t1, t2;
        diagonal_diamond(x, y, s, &t1, &t2);
        value[at({x, y})] = std::max(tri_value(t1, false), tri_value(t2, false));
      }
  }

  // ---- extraction, checked; a failed triangle is split and the extraction repeated ----
  std::vector<Tri> coarse, halves;
  std::vector<std::uint8_t> cover(cell_halves.size(), 0);
  std::vector<std::uint8_t> used(n, 0), held(n, 0);
  // Coarse triangle i's samples: samples[sample_begin[i], sample_begin[i + 1]), the worst first.
  std::vector<VertexId> samples;
  std::vector<std::uint32_t> sample_begin;
  std::vector<Tri> stack;
  auto corners = [&](const Tri& t) {  // counter-clockwise in the working plane
    return hand > 0 ? std::array<P, 3>{t.a, t.b, t.c} : std::array<P, 3>{t.a, t.c, t.b};
  };
  // Kept: the triangles of cells the bintree leaves whole, and of everything that is no
  // plain cell.
  auto kept = [&](std::size_t t) {
    const std::uint32_t cell = tri_cell[t];
    return !(cell != kNone && pure(cell) && cover[cell] < 2);
  };
  auto cell_of = [&](const Tri& t) {
    return static_cast<std::size_t>(std::min({t.a.y, t.b.y, t.c.y})) * CC + std::min({t.a.x, t.b.x, t.c.x});
  };
  bool ok = false;
  for (int round = 0; round < kRounds && !ok; ++round) {
    coarse.clear();
    halves.clear();
    std::fill(cover.begin(), cover.end(), 0);
    for (int by = 0; by * kBlock < CR; ++by)
      for (int bx = 0; bx * kBlock < CC; ++bx) {
        Tri t1, t2;
        diagonal_diamond(bx * kBlock + kBlock / 2, by * kBlock + kBlock / 2, kBlock / 2, &t1, &t2);
        stack.assign({t2, t1});
        while (!stack.empty()) {
          const Tri t = stack.back();
          stack.pop_back();
          if (is_half_cell(t)) {
            const int x0 = std::min({t.a.x, t.b.x, t.c.x}), y0 = std::min({t.a.y, t.b.y, t.c.y});
            if (x0 < 0 || y0 < 0 || x0 >= CC || y0 >= CR) continue;
            const std::size_t cell = static_cast<std::size_t>(y0) * CC + x0;
            if (!pure(cell)) continue;
            ++cover[cell];
            halves.push_back(t);
            continue;
          }
          const P m = mid(t.a, t.b);
          if (inside(t.a) && inside(t.b) && inside(t.c) && inside(m) && value[at(m)] <= select_eps) {
            coarse.push_back(t);
            continue;
          }
          stack.push_back({t.b, t.c, m});
          stack.push_back({t.c, t.a, m});
        }
      }
    // The vertices that stay: every vertex of a triangle kept or made.
    std::fill(used.begin(), used.end(), 0);
    for (std::size_t t = 0; t < nt; ++t)
      if (kept(t))
        for (int k = 0; k < 3; ++k) used[org[3 * t + k]] = 1;
    for (const auto* list : {&halves, &coarse})
      for (const Tri& t : *list)
        if (list == &coarse || cover[cell_of(t)] == 1)
          for (const P& p : {t.a, t.b, t.c}) used[vertex(p)] = 1;
    // Every removed post goes to the coarse triangle that holds it, within eps.
    std::fill(held.begin(), held.end(), 0);
    sample_begin.assign(1, 0);
    samples.clear();
    std::vector<std::uint32_t> failed;
    for (std::uint32_t i = 0; i < coarse.size(); ++i) {
      const auto c = corners(coarse[i]);
      const Vec3 &A = world(c[0]), &B = world(c[1]), &Cw = world(c[2]);
      bool fine = well_shaped(A, B, Cw);
      const Plane pl = plane_through(A, B, Cw);
      double worst = -1;
      if (fine)
        fine = for_each_post(coarse[i], [&](int x, int y) {
          const VertexId v = vertex({x, y});
          if (used[v] || held[v]) return true;
          const Vec3& q = points[v];
          if (orient2d_filtered(A, B, q) < 0 || orient2d_filtered(B, Cw, q) < 0 || orient2d_filtered(Cw, A, q) < 0)
            return true;  // a neighbour's
          const double e = plane_error(A, pl, q.x, q.y, q.z);
          if (!(e <= eps)) return false;
          held[v] = 1;
          samples.push_back(v);
          if (e > worst) {
            worst = e;
            std::swap(samples[sample_begin[i]], samples.back());
          }
          return true;
        });
      if (!fine) failed.push_back(i);
      sample_begin.push_back(static_cast<std::uint32_t>(samples.size()));
    }
    // A post no triangle holds (outside every triangle it lies in, on a warped grid)
    // fails the triangles it lies in.
    std::size_t removed = 0;
    for (std::size_t v = 0; v < n; ++v) removed += in_mesh[v] && !used[v];
    for (std::uint32_t i = 0; i < coarse.size() && removed != samples.size(); ++i)
      for_each_post(coarse[i], [&](int x, int y) {
        const VertexId v = vertex({x, y});
        if (used[v] || held[v]) return true;
        failed.push_back(i);
        return false;
      });
    for (const std::uint32_t i : failed) value[at(mid(coarse[i].a, coarse[i].b))] = kInfF;
    ok = failed.empty();
  }
  if (!ok || coarse.empty()) return out;
  std::vector<float>().swap(value);
  std::vector<std::uint8_t>().swap(special);
  std::vector<std::uint8_t>().swap(held);

  // ---- the new surface ----
  Mesh m;
  auto& o = m.origin_array();
  auto& f = m.flag_array();
  std::size_t total = coarse.size();
  for (std::size_t t = 0; t < nt; ++t) total += kept(t);
  for (const Tri& t : halves) total += cover[cell_of(t)] == 1;
  o.reserve(3 * total);
  f.reserve(3 * total);
  for (std::size_t t = 0; t < nt; ++t) {
    if (!kept(t)) continue;
    for (int k = 0; k < 3; ++k) {
      o.push_back(org[3 * t + k]);
      f.push_back(flg[3 * t + k]);
    }
  }
  std::vector<std::uint32_t>().swap(tri_cell);
  for (const Tri& t : halves) {
    if (cover[cell_of(t)] != 1) continue;
    for (const P& p : corners(t)) {
      o.push_back(vertex(p));
      f.push_back(0);
    }
  }
  const auto first_coarse = static_cast<TriangleId>(o.size() / 3);
  for (const Tri& t : coarse)
    for (const P& p : corners(t)) {
      o.push_back(vertex(p));
      f.push_back(0);
    }
  m.twin_array().assign(o.size(), kNone);
  try {
    m.build_twins();
  } catch (const RuntimeError&) {
    return out;  // cannot happen for a conforming extraction
  }
  // The outline must be the same.
  std::size_t outline_after = 0;
  for (const HalfEdgeId t : m.twins()) outline_after += t == kNone;
  if (outline_before != outline_after) return out;
  std::size_t removed = 0;
  for (std::size_t v = 0; v < n; ++v) removed += in_mesh[v] && !used[v];
  if (removed != samples.size()) return out;  // every removed vertex is a sample, once
  out.counts.assign(m.num_triangles(), 0);
  for (std::size_t i = 0; i < coarse.size(); ++i) out.counts[first_coarse + i] = sample_begin[i + 1] - sample_begin[i];
  out.mesh = std::move(m);
  out.samples = std::move(samples);
  out.removed = removed;
  return out;
}

}  // namespace tnm
