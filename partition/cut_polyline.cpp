#include "partition/cut_polyline.hpp"

#include <gmp.h>

#include <algorithm>
#include <cmath>

namespace tnm {
namespace {

// RAII wrapper for an mpq_t.
struct Q {
  mpq_t v;
  Q() { mpq_init(v); }
  explicit Q(double d) { mpq_init(v); mpq_set_d(v, d); }
  ~Q() { mpq_clear(v); }
  Q(const Q&) = delete;
  Q& operator=(const Q&) = delete;
};

// Nearest double to an exact rational (mpq_get_d truncates towards zero).
double round_nearest(const mpq_t q) {
  const double d = mpq_get_d(q);
  double best = d;
  Q err_best, tmp, cand;
  mpq_set_d(cand.v, d);
  mpq_sub(err_best.v, q, cand.v);
  mpq_abs(err_best.v, err_best.v);
  for (double c : {std::nextafter(d, -INFINITY), std::nextafter(d, INFINITY)}) {
    if (!std::isfinite(c)) continue;
    mpq_set_d(cand.v, c);
    mpq_sub(tmp.v, q, cand.v);
    mpq_abs(tmp.v, tmp.v);
    if (mpq_cmp(tmp.v, err_best.v) < 0) {
      mpq_set(err_best.v, tmp.v);
      best = c;
    }
  }
  return best;
}

// y of the segment p-q at x = X, exactly: p.y + (X - p.x) (q.y - p.y) / (q.x - p.x).
double exact_at(double px, double py, double qx, double qy, double X) {
  Q a(X), b(px), c(qy), d(py), e(qx), t, u;
  mpq_sub(t.v, a.v, b.v);   // X - px
  mpq_sub(u.v, c.v, d.v);   // qy - py
  mpq_mul(t.v, t.v, u.v);
  mpq_sub(u.v, e.v, b.v);   // qx - px
  mpq_div(t.v, t.v, u.v);
  mpq_add(t.v, t.v, d.v);
  return round_nearest(t.v);
}

struct Cut {
  double t;        // parameter along the segment (for ordering; near ties merged below)
  Vec2 p;
  bool vertical;   // crossing of a vertical line (p.x is the line) or a horizontal one
};

}  // namespace

Vec2 cross_vertical(Vec2 p, Vec2 q, double X) { return {X, exact_at(p.x, p.y, q.x, q.y, X)}; }
Vec2 cross_horizontal(Vec2 p, Vec2 q, double Y) { return {exact_at(p.y, p.x, q.y, q.x, Y), Y}; }

std::vector<PolylinePiece> cut_polyline(const TilingScheme& s, std::span<const Vec3> in, bool closed) {
  std::vector<PolylinePiece> out;
  if (in.size() < 2) return out;
  std::vector<Vec3> pts(in.begin(), in.end());
  if (closed) pts.push_back(in.front());

  // 1. The refined polyline: input vertices with every grid-line crossing inserted.
  struct RefPoint {
    Vec3 p;
    std::size_t input;  // index of the input vertex at or before it
  };
  std::vector<RefPoint> ref;
  std::vector<Cut> cuts, merged;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const Vec3 a = pts[i], b = pts[i + 1];
    ref.push_back({a, i});
    cuts.clear();
    const double lo_x = std::min(a.x, b.x), hi_x = std::max(a.x, b.x);
    for (int c = 1; c < s.cols; ++c) {
      const double X = s.line_x(c);
      if (X > lo_x && X < hi_x) cuts.push_back({(X - a.x) / (b.x - a.x), cross_vertical(a.xy(), b.xy(), X), true});
    }
    const double lo_y = std::min(a.y, b.y), hi_y = std::max(a.y, b.y);
    for (int r = 1; r < s.rows; ++r) {
      const double Y = s.line_y(r);
      if (Y > lo_y && Y < hi_y) cuts.push_back({(Y - a.y) / (b.y - a.y), cross_horizontal(a.xy(), b.xy(), Y), false});
    }
    std::sort(cuts.begin(), cuts.end(), [](const Cut& u, const Cut& v) { return u.t < v.t; });
    merged.clear();
    for (const Cut& c : cuts) {
      if (!merged.empty() && merged.back().vertical != c.vertical && std::abs(merged.back().t - c.t) < 1e-12) {
        // Through a corner: x from the vertical line, y from the horizontal one.
        const Vec2 v = merged.back().vertical ? merged.back().p : c.p;
        const Vec2 h = merged.back().vertical ? c.p : merged.back().p;
        merged.back().p = {v.x, h.y};
        continue;
      }
      merged.push_back(c);
    }
    for (const Cut& c : merged) {
      const double t = std::clamp(c.t, 0.0, 1.0);
      const double z = std::isnan(a.z) || std::isnan(b.z) ? std::nan("") : a.z + t * (b.z - a.z);
      ref.push_back({{c.p.x, c.p.y, z}, i});
    }
  }
  ref.push_back({pts.back(), pts.size() - 1});

  // 2. Each refined sub-segment lies in one tile (its midpoint's); group runs.
  auto seg_tile = [&](std::size_t j) {
    return s.tile_of(0.5 * (ref[j].p.x + ref[j + 1].p.x), 0.5 * (ref[j].p.y + ref[j + 1].p.y));
  };
  PolylinePiece cur;
  cur.tile = seg_tile(0);
  cur.points = {ref[0].p};
  cur.first_vertex = 0;
  for (std::size_t j = 0; j + 1 < ref.size(); ++j) {
    const TileKey k = seg_tile(j);
    if (!(k == cur.tile)) {
      cur.ends_at_border = true;
      out.push_back(std::move(cur));
      cur = PolylinePiece{};
      cur.tile = k;
      cur.points = {ref[j].p};
      cur.starts_at_border = true;
      cur.first_vertex = ref[j].input;
    }
    cur.points.push_back(ref[j + 1].p);
  }
  out.push_back(std::move(cur));

  if (closed && out.size() >= 2 && out.front().tile == out.back().tile) {
    // The ring's start is not a border point: join its last piece to its first.
    PolylinePiece last = std::move(out.back());
    out.pop_back();
    last.points.insert(last.points.end(), out.front().points.begin() + 1, out.front().points.end());
    last.ends_at_border = out.front().ends_at_border;
    out.front() = std::move(last);
  } else if (closed && out.size() == 1) {
    out[0].points.pop_back();  // the ring never left its tile: drop the closing repeat
    out[0].closed = true;
  }
  return out;
}

}  // namespace tnm
