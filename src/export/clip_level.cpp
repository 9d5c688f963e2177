// clip_surface / clip_polyline: Sutherland-Hodgman clipping against the AOI's convex
// pieces with canonical clip points (see clip_level.hpp for why they weld exactly).
#include "export/clip_level.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <unordered_map>

#include "core/error.hpp"
#include "model/predicates.hpp"

namespace tnm {
namespace {

bool lex_less(const Vec3& a, const Vec3& b) {
  if (a.x != b.x) return a.x < b.x;
  if (a.y != b.y) return a.y < b.y;
  return a.z < b.z;
}
bool lex_less(const Vec2& a, const Vec2& b) { return a.x != b.x ? a.x < b.x : a.y < b.y; }
bool same_xy(const Vec3& a, const Vec3& b) { return a.x == b.x && a.y == b.y; }
bool same_xy(const Vec3& a, const Vec2& b) { return a.x == b.x && a.y == b.y; }

// p lies on the line of segment ab (a, b in canonical order): strictly inside the segment?
bool strictly_between(const Vec3& a, const Vec3& b, Vec2 p) {
  if (a.x != b.x) return std::min(a.x, b.x) < p.x && p.x < std::max(a.x, b.x);
  return std::min(a.y, b.y) < p.y && p.y < std::max(a.y, b.y);
}

// p exactly on segment ab, a before b lexicographically: z linear along the edge.
Vec3 on_edge(const Vec3& a, const Vec3& b, Vec2 p) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double t = std::abs(dx) >= std::abs(dy) ? (p.x - a.x) / dx : (p.y - a.y) / dy;
  return {p.x, p.y, a.z + t * (b.z - a.z)};
}

// z at p on the plane of triangle T (barycentric, relative to T[0]).
double plane_z(const Vec3* T, Vec2 p) {
  const double x1 = T[1].x - T[0].x, y1 = T[1].y - T[0].y, x2 = T[2].x - T[0].x, y2 = T[2].y - T[0].y;
  const double px = p.x - T[0].x, py = p.y - T[0].y;
  const double det = x1 * y2 - x2 * y1;
  if (det == 0) return T[0].z;
  const double u = (px * y2 - x2 * py) / det, v = (x1 * py - px * y1) / det;
  return T[0].z + u * (T[1].z - T[0].z) + v * (T[2].z - T[0].z);
}

// An AOI corner p in closed triangle T: a vertex of T, a point of one of its edges
// (canonical, as the neighbour across the edge computes it) or inside.
Vec3 point_in_triangle(const Vec3* T, Vec2 p) {
  for (int i = 0; i < 3; ++i)
    if (same_xy(T[i], p)) return T[i];
  for (int i = 0; i < 3; ++i) {
    Vec3 a = T[i], b = T[(i + 1) % 3];
    if (orient2d(a.xy(), b.xy(), p) != 0) continue;
    if (lex_less(b, a)) std::swap(a, b);
    if (strictly_between(a, b, p)) return on_edge(a, b, p);
  }
  return {p.x, p.y, plane_z(T, p)};
}

// A polygon point during clipping. `line` is the piece edge it was made on (its side
// against that line is 0 by definition, whatever its rounded coordinates say); `corner`
// is the piece corner it is (exact coordinates).
struct CP {
  Vec3 p;
  int line = -1;
  int corner = -1;
  // False for a point made where a mesh edge crosses a diagonal between two pieces: it
  // only joins the pieces and is dropped from the merged result (on both sides of the
  // edge, by the same rule), so diagonals leave no trace.
  bool keep = true;
};
// What the polygon edge leaving a point lies on: a triangle edge (corners a -> b) or a
// piece edge line (a).
struct Sup {
  bool mesh = true;
  int a = 0, b = 0;
};

int side(const CP& c, int k, const std::vector<Vec2>& P) {
  const int m = static_cast<int>(P.size());
  if (c.line == k || c.corner == k || c.corner == (k + 1) % m) return 0;
  return orient2d(P[k], P[(k + 1) % m], c.p.xy());
}

class Clipper {
 public:
  // The convex polygon triangle T ∩ piece P (possibly empty) into poly_.
  void clip(const Vec3* T, const AoiPiece& piece) {
    const std::vector<Vec2>& P = piece.ring;
    const int m = static_cast<int>(P.size());
    pts_.assign({CP{T[0]}, CP{T[1]}, CP{T[2]}});
    sup_.assign({Sup{true, 0, 1}, Sup{true, 1, 2}, Sup{true, 2, 0}});
    for (int k = 0; k < m && pts_.size() >= 3; ++k) {
      const std::size_t n = pts_.size();
      sides_.resize(n);
      bool any_out = false;
      for (std::size_t i = 0; i < n; ++i) {
        sides_[i] = side(pts_[i], k, P);
        any_out |= sides_[i] < 0;
      }
      if (!any_out) continue;
      out_.clear();
      osup_.clear();
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t j = (i + 1) % n;
        const int sc = sides_[i], sn = sides_[j];
        if (sc >= 0) {
          if (sn >= 0) {
            emit(pts_[i], sup_[i]);
          } else if (sc == 0) {
            emit(pts_[i], Sup{false, k, 0});
          } else {
            emit(pts_[i], sup_[i]);
            emit(crossing(T, piece, pts_[i], pts_[j], sup_[i], k), Sup{false, k, 0});
          }
        } else if (sn > 0) {
          emit(crossing(T, piece, pts_[i], pts_[j], sup_[i], k), sup_[i]);
        }
      }
      dedupe();
      pts_.swap(out_);
      sup_.swap(osup_);
    }
    if (pts_.size() < 3) pts_.clear();
  }

  const std::vector<CP>& polygon() const { return pts_; }

 private:
  void emit(const CP& c, const Sup& s) {
    out_.push_back(c);
    osup_.push_back(s);
  }

  // Merges cyclically consecutive points at the same x, y: the merged point keeps the
  // first one's coordinates and tags and the second one's outgoing edge.
  void dedupe() {
    if (out_.size() < 2) return;
    std::size_t w = 0;
    for (std::size_t i = 0; i < out_.size(); ++i) {
      if (w > 0 && same_xy(out_[w - 1].p, out_[i].p)) {
        merge_into(out_[w - 1], out_[i]);
        osup_[w - 1] = osup_[i];
        continue;
      }
      out_[w] = out_[i];
      osup_[w] = osup_[i];
      ++w;
    }
    while (w > 1 && same_xy(out_[w - 1].p, out_[0].p)) {
      merge_into(out_[w - 1], out_[0]);
      out_[0] = out_[w - 1];
      --w;
    }
    out_.resize(w);
    osup_.resize(w);
  }
  static void merge_into(CP& keep, const CP& other) {
    if (keep.corner < 0) keep.corner = other.corner;
    if (keep.line < 0) keep.line = other.line;
    keep.keep = keep.keep || other.keep;
  }

  static CP crossing(const Vec3* T, const AoiPiece& piece, const CP& c, const CP& n, const Sup& s, int k) {
    const std::vector<Vec2>& P = piece.ring;
    const int m = static_cast<int>(P.size());
    const Vec2 p = P[k], q = P[(k + 1) % m];
    if (s.mesh) {
      CP x{edge_line_crossing(T[s.a], T[s.b], p, q), k, -1};
      if (same_xy(x.p, p)) x.corner = k;
      if (same_xy(x.p, q)) x.corner = (k + 1) % m;
      x.keep = piece.outline[k] || x.corner >= 0;
      return x;
    }
    // Along piece line l: consecutive lines meet at a piece corner (exact).
    const int l = s.a;
    if (l == (k + m - 1) % m) return CP{point_in_triangle(T, P[k]), -1, k};
    if (l == (k + 1) % m) return CP{point_in_triangle(T, q), -1, (k + 1) % m};
    // Two non-adjacent lines meet outside the piece: a transient point a later line
    // removes; its coordinates only steer that decision.
    const double dc = (q.x - p.x) * (c.p.y - p.y) - (q.y - p.y) * (c.p.x - p.x);
    const double dn = (q.x - p.x) * (n.p.y - p.y) - (q.y - p.y) * (n.p.x - p.x);
    const double t = std::clamp(dc / (dc - dn), 0.0, 1.0);
    const Vec2 x{c.p.x + t * (n.p.x - c.p.x), c.p.y + t * (n.p.y - c.p.y)};
    return CP{{x.x, x.y, plane_z(T, x)}, k, -1};
  }

  std::vector<CP> pts_, out_;
  std::vector<Sup> sup_, osup_;
  std::vector<int> sides_, ring_;
};

// Ear triangulation of a simple polygon (CCW): index triples into poly; only ears of
// positive area (exact) with no other polygon point in or on them. What is left when no
// such ear exists has no area.
void ear_triangulate(const std::vector<CP>& poly, std::vector<int>& ring,
                     std::vector<std::array<int, 3>>& tris) {
  tris.clear();
  ring.resize(poly.size());
  for (std::size_t i = 0; i < ring.size(); ++i) ring[i] = static_cast<int>(i);
  while (ring.size() >= 3) {
    bool cut = false;
    const std::size_t n = ring.size();
    for (std::size_t i = 0; i < n && !cut; ++i) {
      const int a = ring[(i + n - 1) % n], b = ring[i], c = ring[(i + 1) % n];
      const Vec2 pa = poly[a].p.xy(), pb = poly[b].p.xy(), pc = poly[c].p.xy();
      if (orient2d(pa, pb, pc) <= 0) continue;
      bool empty = true;
      for (std::size_t j = 0; j < n && empty; ++j) {
        const int o = ring[j];
        if (o == a || o == b || o == c) continue;
        const Vec2 q = poly[o].p.xy();
        if (q == pa || q == pb || q == pc) continue;  // a pinch point repeats a corner
        empty = !(orient2d(pa, pb, q) >= 0 && orient2d(pb, pc, q) >= 0 && orient2d(pc, pa, q) >= 0);
      }
      if (!empty) continue;
      tris.push_back({a, b, c});
      ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(i));
      cut = true;
    }
    if (!cut) break;
  }
}

bool has_area(const std::vector<CP>& poly) {
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i)
    if (orient2d(poly[(i + n - 1) % n].p.xy(), poly[i].p.xy(), poly[(i + 1) % n].p.xy()) > 0) return true;
  return false;
}

// Triangle T ∩ AOI as closed loops (CCW): the union of T ∩ piece over the candidate
// pieces, their shared diagonal segments cancelled and the points that only joined
// pieces dropped. False if the edges do not close into loops (then the caller
// triangulates piece by piece).
class RegionBuilder {
 public:
  bool build(const Vec3* T, const std::vector<std::uint32_t>& cand, const Aoi& aoi, Clipper& clipper) {
    edges_.clear();
    loops.clear();
    for (std::uint32_t c : cand) {
      clipper.clip(T, aoi.pieces()[c]);
      const auto& poly = clipper.polygon();
      if (poly.size() < 3 || !has_area(poly)) continue;
      for (std::size_t i = 0; i < poly.size(); ++i)
        edges_.push_back({poly[i], poly[(i + 1) % poly.size()], false, false});
    }
    // A diagonal segment inside T is an edge of both pieces' polygons, once each way.
    for (std::size_t i = 0; i < edges_.size(); ++i) {
      if (edges_[i].dead) continue;
      for (std::size_t j = i + 1; j < edges_.size(); ++j)
        if (!edges_[j].dead && same_xy(edges_[i].a.p, edges_[j].b.p) &&
            same_xy(edges_[i].b.p, edges_[j].a.p)) {
          edges_[i].dead = edges_[j].dead = true;
          break;
        }
    }
    for (std::size_t s = 0; s < edges_.size(); ++s) {
      if (edges_[s].dead || edges_[s].used) continue;
      std::vector<CP> loop;
      std::size_t cur = s;
      edges_[cur].used = true;
      loop.push_back(edges_[cur].a);
      while (!same_xy(edges_[cur].b.p, edges_[s].a.p)) {
        std::size_t best = kNone;
        double best_turn = -10;
        const Vec3 &u = edges_[cur].a.p, &v = edges_[cur].b.p;
        for (std::size_t e = 0; e < edges_.size(); ++e) {
          if (edges_[e].dead || edges_[e].used || !same_xy(edges_[e].a.p, v)) continue;
          // At a pinch point take the sharpest left turn: loops stay simple.
          const Vec3& w = edges_[e].b.p;
          const double turn = std::atan2((v.x - u.x) * (w.y - v.y) - (v.y - u.y) * (w.x - v.x),
                                         (v.x - u.x) * (w.x - v.x) + (v.y - u.y) * (w.y - v.y));
          if (turn > best_turn) {
            best_turn = turn;
            best = e;
          }
        }
        if (best == kNone) return false;
        cur = best;
        edges_[cur].used = true;
        loop.push_back(edges_[cur].a);
      }
      std::vector<CP> kept;
      for (const CP& c : loop)
        if (c.keep) kept.push_back(c);
      if (kept.size() >= 3) loops.push_back(std::move(kept));
    }
    return true;
  }

  std::vector<std::vector<CP>> loops;

 private:
  struct DEdge {
    CP a, b;
    bool dead, used;
  };
  std::vector<DEdge> edges_;
};

std::uint64_t mix(std::uint64_t h) {
  h ^= h >> 30;
  h *= 0xbf58476d1ce4e5b9ull;
  h ^= h >> 27;
  h *= 0x94d049bb133111ebull;
  return h ^ (h >> 31);
}
struct BitsHash {
  std::size_t operator()(const Vec3& v) const {
    return mix(std::bit_cast<std::uint64_t>(v.x) ^
               mix(std::bit_cast<std::uint64_t>(v.y) ^ mix(std::bit_cast<std::uint64_t>(v.z))));
  }
};
struct BitsEqual {
  bool operator()(const Vec3& a, const Vec3& b) const {
    return std::bit_cast<std::uint64_t>(a.x) == std::bit_cast<std::uint64_t>(b.x) &&
           std::bit_cast<std::uint64_t>(a.y) == std::bit_cast<std::uint64_t>(b.y) &&
           std::bit_cast<std::uint64_t>(a.z) == std::bit_cast<std::uint64_t>(b.z);
  }
};

Box2 bounds_of(const Vec3* T, int n) {
  Box2 b;
  for (int i = 0; i < n; ++i) b.expand(T[i].x, T[i].y);
  return b;
}

bool strictly_inside(const std::vector<Vec2>& P, Vec2 p) {
  for (std::size_t k = 0; k < P.size(); ++k)
    if (orient2d(P[k], P[(k + 1) % P.size()], p) <= 0) return false;
  return true;
}
bool inside_or_on(const std::vector<Vec2>& P, Vec2 p) {
  for (std::size_t k = 0; k < P.size(); ++k)
    if (orient2d(P[k], P[(k + 1) % P.size()], p) < 0) return false;
  return true;
}

}  // namespace

Vec3 edge_line_crossing(Vec3 a, Vec3 b, Vec2 p, Vec2 q) {
  if (lex_less(b, a)) std::swap(a, b);
  if (lex_less(q, p)) std::swap(p, q);
  if (orient2d(p, q, a.xy()) == 0) return a;
  if (orient2d(p, q, b.xy()) == 0) return b;
  // The line passes through p (or q), which lies on the edge: that point, exactly.
  if (orient2d(a.xy(), b.xy(), p) == 0 && strictly_between(a, b, p)) return on_edge(a, b, p);
  if (orient2d(a.xy(), b.xy(), q) == 0 && strictly_between(a, b, q)) return on_edge(a, b, q);
  double t;
  if (p.x == q.x) {
    t = (p.x - a.x) / (b.x - a.x);
  } else if (p.y == q.y) {
    t = (p.y - a.y) / (b.y - a.y);
  } else {
    const double da = (q.x - p.x) * (a.y - p.y) - (q.y - p.y) * (a.x - p.x);
    const double db = (q.x - p.x) * (b.y - p.y) - (q.y - p.y) * (b.x - p.x);
    t = da / (da - db);
  }
  t = std::clamp(t, 0.0, 1.0);
  Vec3 r{a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.z + t * (b.z - a.z)};
  if (p.x == q.x) r.x = p.x;
  if (p.y == q.y) r.y = p.y;
  return r;
}

ClippedSurface clip_surface(const LevelSurface& s, const Aoi& aoi, ClipMode mode) {
  const std::size_t nv = s.vertices.size();
  if (nv >= (std::size_t{1} << 31))
    throw RuntimeError("export: AOI clip of a surface with more than 2^31 vertices");
  ClippedSurface out;
  out.surface.level = s.level;
  out.fate.assign(s.triangles.size(), 0);
  // Triangles as references: an input vertex index, or nv + j for created point j.
  std::vector<std::array<std::uint32_t, 3>> refs;
  std::vector<Vec3> created;
  std::unordered_map<Vec3, std::uint32_t, BitsHash, BitsEqual> created_id;
  std::vector<std::uint32_t> cand;
  std::vector<std::array<int, 3>> tris;
  std::vector<int> ring;
  Clipper clipper;
  RegionBuilder region;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const auto& tri = s.triangles[t];
    const Vec3 T[3] = {s.vertices[tri[0]], s.vertices[tri[1]], s.vertices[tri[2]]};
    aoi.pieces_meeting(bounds_of(T, 3), cand);
    if (cand.empty()) continue;
    // Inside one piece (or, for whole triangles, a corner strictly inside any): whole.
    bool whole = false;
    for (std::uint32_t c : cand) {
      const auto& P = aoi.pieces()[c].ring;
      if (mode == ClipMode::whole_triangles) {
        whole =
            strictly_inside(P, T[0].xy()) || strictly_inside(P, T[1].xy()) || strictly_inside(P, T[2].xy());
      } else {
        whole = inside_or_on(P, T[0].xy()) && inside_or_on(P, T[1].xy()) && inside_or_on(P, T[2].xy());
      }
      if (whole) break;
    }
    if (whole) {
      refs.push_back(tri);
      out.fate[t] = 1;
      continue;
    }
    const auto ref = [&](const Vec3& p) -> std::uint32_t {
      for (int k = 0; k < 3; ++k)
        if (same_xy(T[k], p)) return tri[k];
      const auto [it, fresh] = created_id.try_emplace(p, static_cast<std::uint32_t>(created.size()));
      if (fresh) created.push_back(p);
      return static_cast<std::uint32_t>(nv) + it->second;
    };
    if (region.build(T, cand, aoi, clipper)) {
      if (region.loops.empty()) continue;
      const auto& L = region.loops;
      const bool is_t = L.size() == 1 && L[0].size() == 3 && [&] {
        for (const CP& c : L[0])
          if (!same_xy(c.p, T[0]) && !same_xy(c.p, T[1]) && !same_xy(c.p, T[2])) return false;
        return true;
      }();
      if (is_t || mode == ClipMode::whole_triangles) {
        refs.push_back(tri);
        out.fate[t] = 1;
        continue;
      }
      for (const auto& loop : L) {
        ear_triangulate(loop, ring, tris);
        for (const auto& e : tris) refs.push_back({ref(loop[e[0]].p), ref(loop[e[1]].p), ref(loop[e[2]].p)});
        if (!tris.empty()) out.fate[t] = 2;
      }
      continue;
    }
    // Fallback (edges that do not close, from rounding in a near-degenerate case):
    // each piece's part on its own.
    for (std::uint32_t c : cand) {
      clipper.clip(T, aoi.pieces()[c]);
      if (clipper.polygon().empty()) continue;
      ear_triangulate(clipper.polygon(), ring, tris);
      if (tris.empty()) continue;
      if (mode == ClipMode::whole_triangles) {
        refs.push_back(tri);
        out.fate[t] = 1;
        break;
      }
      const auto& poly = clipper.polygon();
      for (const auto& e : tris) refs.push_back({ref(poly[e[0]].p), ref(poly[e[1]].p), ref(poly[e[2]].p)});
      out.fate[t] = 2;
    }
  }
  // Number the used input vertices in input order, then the created points.
  std::vector<std::uint32_t> id(nv, kNone);
  for (const auto& r : refs)
    for (std::uint32_t v : r)
      if (v < nv) id[v] = 0;
  auto& vs = out.surface.vertices;
  for (std::size_t v = 0; v < nv; ++v)
    if (id[v] == 0) {
      id[v] = static_cast<std::uint32_t>(vs.size());
      vs.push_back(s.vertices[v]);
    }
  const auto base = static_cast<std::uint32_t>(vs.size());
  vs.insert(vs.end(), created.begin(), created.end());
  out.surface.triangles.reserve(refs.size());
  for (const auto& r : refs) {
    std::array<std::uint32_t, 3> t;
    for (int i = 0; i < 3; ++i) t[i] = r[i] < nv ? id[r[i]] : base + (r[i] - static_cast<std::uint32_t>(nv));
    out.surface.triangles.push_back(t);
  }
  return out;
}

std::vector<ClippedPolyline> clip_polyline(std::span<const Vec3> points, const Aoi& aoi) {
  std::vector<ClippedPolyline> out;
  if (points.size() < 2) return out;
  struct Interval {
    double t0, t1;
    CP a, b;
  };
  std::vector<Interval> iv;
  std::vector<std::uint32_t> cand;
  ClippedPolyline cur;
  bool last_keep = true;  // whether cur's last point stays (false: it only joins two pieces)
  const auto close = [&] {
    if (cur.points.size() >= 2) out.push_back(std::move(cur));
    cur = ClippedPolyline{};
  };
  const auto append = [&](const CP& c) {
    // A point where the line crosses a diagonal inside the AOI is not a vertex of the
    // clipped mesh (clip_surface drops it), so the line drops it too.
    if (!cur.points.empty() && !last_keep && cur.points.size() >= 2) cur.points.pop_back();
    cur.points.push_back(c.p);
    last_keep = c.keep;
  };
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    const Vec3 u = points[i], v = points[i + 1];
    const Vec3 E[2] = {u, v};
    aoi.pieces_meeting(bounds_of(E, 2), cand);
    iv.clear();
    const double dx = v.x - u.x, dy = v.y - u.y;
    const auto param = [&](const Vec3& p) { return (p.x - u.x) * dx + (p.y - u.y) * dy; };
    for (std::uint32_t c : cand) {
      const AoiPiece& piece = aoi.pieces()[c];
      const auto& P = piece.ring;
      const int m = static_cast<int>(P.size());
      CP s{u}, e{v};
      bool empty = false;
      const auto cross = [&](int k) {
        CP x{edge_line_crossing(u, v, P[k], P[(k + 1) % m]), k, -1};
        if (same_xy(x.p, P[k])) x.corner = k;
        if (same_xy(x.p, P[(k + 1) % m])) x.corner = (k + 1) % m;
        x.keep = piece.outline[k] || x.corner >= 0 || same_xy(x.p, u) || same_xy(x.p, v);
        return x;
      };
      for (int k = 0; k < m && !empty; ++k) {
        const int ss = side(s, k, P), se = side(e, k, P);
        if (ss < 0 && se < 0) {
          empty = true;
        } else if (ss < 0) {
          s = se == 0 ? e : cross(k);
        } else if (se < 0) {
          e = ss == 0 ? s : cross(k);
        }
      }
      if (empty || same_xy(s.p, e.p)) continue;
      iv.push_back({param(s.p), param(e.p), s, e});
    }
    std::sort(iv.begin(), iv.end(), [](const Interval& x, const Interval& y) { return x.t0 < y.t0; });
    bool on_this_edge = false;  // cur's last point comes from an interval of this edge
    for (const Interval& x : iv) {
      if (!cur.points.empty() && same_xy(cur.points.back(), x.a.p)) {
        if (!x.a.keep) last_keep = false;
        append(x.b);
      } else if (on_this_edge && x.t0 <= param(cur.points.back())) {
        // A segment along a diagonal lies in both pieces: the intervals overlap.
        if (x.t1 > param(cur.points.back())) append(x.b);
      } else {
        close();
        cur.from_start = i == 0 && same_xy(x.a.p, u);
        cur.points = {x.a.p};
        last_keep = true;  // a part's first point always stays
        append(x.b);
      }
      on_this_edge = true;
    }
    if (!cur.points.empty() && !same_xy(cur.points.back(), v)) {
      last_keep = true;
      close();
    }
  }
  if (!cur.points.empty()) {
    cur.to_end = same_xy(cur.points.back(), points.back());
    close();
  }
  return out;
}

}  // namespace tnm
