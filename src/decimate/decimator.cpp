// Greedy decimation by half-edge collapse with a certified vertical error bound.
//
// The level-building step of the TN-model (DESIGN.md section 4). Vertices are removed
// by half-edge collapse u -> v (v keeps its position: Hoppe's progressive meshes with
// subset placement, so every coarser point set is a subset of the finer one) in the
// order of the L-infinity error they cause, as in Garland & Heckbert, "Fast Polygonal
// Approximation of Terrains and Height Fields" (CMU-CS-95-181), run as decimation.
//
// Guarantee (the certificate): every removed vertex becomes a sample held by the
// triangle that contains it (exact orientation), and every operation re-measures all
// samples of the triangles it changes, so after each accepted collapse or flip every
// finest vertex lies within eps vertically of the surface. Legality keeps a valid disk
// with the same outline (exact orientation, link condition, boundary vertices only
// along exactly collinear boundary edges), every link a path of constrained edges
// within delta (2D) and eps (profile) of its finest chain, and nodes, corners and
// locked vertices in place.
//
// Order: a vertex's key is the error band (eps / kBands) of its cheapest collapse,
// ties by vertex id. Keys start as a lower bound (the error at u alone; 0 on the first
// level, where almost every vertex goes in the first sweep anyway) and are made
// exact when the vertex reaches the top; a vertex whose exact cost falls more than
// kSlackBands higher goes back (lazy evaluation). Keys of queued neighbours are left stale after a
// collapse and re-derived at the top. Within a band the bucket queue sweeps in id order.
// Each triangle keeps its samples in one contiguous range, its worst sample first, so
// checks stream through memory and failing ones stop early.
//
// After the collapses, Lawson flips towards Delaunay are applied where both new
// triangles are well shaped and every affected sample stays within eps.
#include "decimate/decimator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

#include "core/error.hpp"
#include "decimate/fast_predicates.hpp"

namespace tnm {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A collapse may not raise an unlocked vertex's valence above this. Evaluating a vertex
// costs O(valence^2) and happens whenever a neighbour changes, so unbounded hubs (which
// zero-error regions would otherwise grow, e.g. a lake surface fanned from one vertex)
// turn the loop quadratic. Locked vertices are never evaluated and are exempt, so a flat
// region can still be fanned from its corners.
constexpr std::uint32_t kMaxValence = 32;

// Keys are error bands of eps / kBands, ties broken by vertex id: the greedy order is
// kept to within eps / kBands (the triangle counts of the benchmark DEMs change by under
// 0.5% between 8 bands and exact keys) and the queue sweeps in id order within a band.
constexpr std::uint32_t kBands = 8;
// A vertex popped in band b whose exact cost lands within kSlackBands of b is collapsed
// at once instead of going back to the queue (its stale key was usually only a little
// low): a third fewer samples are visited, triangle counts and RMSE stay within 0.3%.
constexpr std::uint32_t kSlackBands = 2;
// Band 0 (errors below eps / kBands: flat and near-planar ground, most collapses) is
// split by edge length, shortest first (classes of factor 2 in length). Taken in id
// order instead, zero-error regions coarsen as a sweep: a few triangles grow huge and
// their samples move with every collapse (quadratic on a large lake); by length they
// coarsen evenly and each sample moves O(log n) times.
constexpr std::uint32_t kLengthClasses = 24;

double dist2(const Vec3& a, const Vec3& b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  return dx * dx + dy * dy;
}

}  // namespace

Decimator::Decimator(Mesh finest, std::span<const Vec3> points, std::span<const LinkChains> chains,
                     std::vector<std::uint8_t> locked, double min_len2)
    : xyz_(points), locked_(std::move(locked)), links_(chains, points.size()) {
  const std::size_t n = points.size();
  if (finest.vertex_bound() > n)
    throw RuntimeError("decimate: the finest mesh uses vertex " + std::to_string(finest.vertex_bound() - 1) +
                       " but the point store has " + std::to_string(n) + " points");
  out_ = finest.outgoing_half_edges();
  out_.resize(n, kNone);
  const std::size_t nt = finest.num_triangles();
  org_ = std::move(finest.origin_array());
  twn_ = std::move(finest.twin_array());
  flg_ = std::move(finest.flag_array());
  dead_.assign(nt, 0);
  sbeg_.assign(nt, 0);
  scnt_.assign(nt, 0);
  // At most n samples live and garbage is compacted once it exceeds them, so 2n slots
  // always suffice; the buffers are never reallocated and only touched where used.
  scapacity_ = 2 * n + 1024;
  sbuf_.reset(new VertexId[scapacity_]);
  sspare_.reset(new VertexId[scapacity_]);
  alive_.assign(n, 0);
  locked_.resize(n, 0);
  for (std::size_t v = 0; v < n; ++v) {
    if (out_[v] != kNone) {
      alive_[v] = 1;
      ++live_;
    }
    if (links_.pinned(static_cast<VertexId>(v))) locked_[v] = 1;
  }
  min_len2_ = min_len2 > 0 ? min_len2 : shortest_edge2(org_, xyz_);
  target_.assign(n, kNoTarget);
}

double shortest_edge2(std::span<const VertexId> origins, std::span<const Vec3> points) {
  double m = std::numeric_limits<double>::infinity();
  for (HalfEdgeId h = 0; h < origins.size(); ++h) m = std::min(m, dist2(points[origins[h]], points[origins[Mesh::next(h)]]));
  return m > 0 && std::isfinite(m) ? m : 1;
}

void Decimator::set_samples(std::span<const VertexId> samples, std::span<const std::uint32_t> counts) {
  std::size_t held = 0;
  for (const std::uint32_t c : counts) held += c;
  if (counts.size() != scnt_.size() || held != samples.size() || ssize_ != 0 || levels_run_ != 0 ||
      held > xyz_.size())
    throw RuntimeError("decimate: samples that do not fit the surface");
  std::size_t at = 0;
  for (std::size_t t = 0; t < counts.size(); ++t) {
    sbeg_[t] = static_cast<std::uint32_t>(at);
    scnt_[t] = counts[t];
    at += counts[t];
  }
  std::copy(samples.begin(), samples.end(), sbuf_.get());
  ssize_ = held;
  slive_ = held;
}

// ---- star of a vertex -------------------------------------------------------------

bool Decimator::gather_ring(VertexId u) {
  std::uint32_t d = 0;
  bool boundary = false;
  const HalfEdgeId start = out_[u];
  HalfEdgeId h = start;
  for (;;) {
    if (d + 2 > ring_.size()) {
      ring_.resize(2 * ring_.size() + 16);
      ring_he_.resize(ring_.size());
    }
    ring_[d] = org_[next(h)];
    ring_he_[d++] = h;
    const HalfEdgeId p = prev(h);
    const HalfEdgeId t = twn_[p];
    if (t == kNone) {
      ring_[d] = org_[p];
      ring_he_[d++] = kNone;
      boundary = true;
      break;
    }
    h = t;
    if (h == start) break;
  }
  ring_n_ = d;
  if (rxyz2_.size() < 2 * d) {
    rxyz2_.resize(2 * ring_.size());
    rtri2_.resize(2 * ring_.size());
    ring_flag_.resize(ring_.size());
  }
  for (std::uint32_t i = 0; i < d; ++i) {
    const HalfEdgeId hi = ring_he_[i];
    const HalfEdgeId in = i > 0 ? ring_he_[i - 1] : (boundary ? kNone : ring_he_[d - 1]);
    ring_flag_[i] =
        static_cast<std::uint8_t>((hi != kNone ? flg_[hi] : 0) | (in != kNone ? flg_[prev(in)] : 0));
    rxyz2_[i] = rxyz2_[i + d] = xyz_[ring_[i]];
    rtri2_[i] = rtri2_[i + d] = hi != kNone ? hi / 3 : kNone;
  }
  ring_boundary_ = boundary;
  return boundary;
}

// Whether w is one of u's neighbours (ring_): a scan of a few ids, cheaper than a
// per-vertex mark array (4 bytes per cell, a cache miss per look-up).
bool Decimator::in_ring(VertexId w) const {
  const VertexId* r = ring_.data();
  for (std::uint32_t i = 0; i < ring_n_; ++i)
    if (r[i] == w) return true;
  return false;
}

// Static rules: which neighbours u may collapse into, whatever the geometry.
bool Decimator::candidate_targets(VertexId u) {
  cand_.clear();
  link_slot_ = kNone;
  c0_ = c1_ = kNone;
  if (!alive_[u] || locked_[u]) return false;
  gather_ring(u);
  const auto d = ring_n_;
  std::uint32_t nc = 0;
  for (std::uint32_t j = 0; j < d; ++j)
    if (ring_flag_[j] & kEdgeConstrained) {
      if (nc == 0)
        c0_ = j;
      else if (nc == 1)
        c1_ = j;
      if (++nc > 2) return false;
    }
  link_slot_ = links_.slot(u);
  if (nc != 0 || link_slot_ != kNone) {
    // A link vertex goes only into a chain neighbour, and only if its two constrained
    // edges are exactly the chain's (no other constrained edge touches u).
    if (nc != 2 || link_slot_ == kNone) return false;
    const VertexId w0 = links_.prev_vertex(link_slot_), w1 = links_.next_vertex(link_slot_);
    const VertexId r0 = ring_[c0_], r1 = ring_[c1_];
    if (!((r0 == w0 && r1 == w1) || (r0 == w1 && r1 == w0))) return false;
  } else {
    c0_ = c1_ = kNone;
  }
  if (ring_boundary_) {
    // The outline never changes: a boundary vertex goes only along the boundary, and
    // only where it is exactly collinear with its two boundary neighbours.
    if (d < 3 || orient2d_filtered(rxyz2_[d - 1], xyz_[u], rxyz2_[0]) != 0) return false;
    for (const std::uint32_t j : {0u, d - 1})
      if (c0_ == kNone || j == c0_ || j == c1_) cand_.push_back(j);
  } else if (c0_ != kNone) {
    cand_.push_back(c0_);
    cand_.push_back(c1_);
  } else {
    for (std::uint32_t j = 0; j < d; ++j) cand_.push_back(j);
  }
  return !cand_.empty();
}

// The new fan around v = ring_[j] that replaces u's star (a window into the doubled ring).
void Decimator::build_fan(std::uint32_t j) {
  const auto d = ring_n_;
  fan_off_ = !ring_boundary_ ? j + 1 : (j == 0 ? 1 : 0);
  fan_n_ = d - 1;
}

bool Decimator::fan_ccw(const Vec3& v) const {
  const Vec3* f = rxyz2_.data() + fan_off_;
  for (std::uint32_t k = 0; k + 1 < fan_n_; ++k)
    if (!well_shaped(v, f[k], f[k + 1])) return false;
  return true;
}

// p lies in the closed wedge k (each wedge of a valid fan spans less than a half-turn).
bool Decimator::in_wedge(const Vec3& v, std::uint32_t k, const Vec3& p) const {
  const Vec3* f = rxyz2_.data() + fan_off_;
  return orient2d_filtered(v, f[k], p) >= 0 && orient2d_filtered(v, f[k + 1], p) <= 0;
}

// The wedge holding p, searched outwards from k0; kNone if none does (p outside). Wedge
// k holds p iff p is left of (or on) ray k and right of (or on) ray k+1; each ray's
// side is computed once.
std::uint32_t Decimator::locate(const Vec3& v, const Vec3& p, std::uint32_t k0) const {
  if (fan_n_ < 2) return kNone;
  const std::uint32_t nw = fan_n_ - 1;
  if (k0 >= nw) k0 = nw - 1;
  const Vec3* f = rxyz2_.data() + fan_off_;
  constexpr std::uint32_t kCache = 64;
  if (fan_n_ > kCache) {
    for (std::uint32_t k = 0; k < nw; ++k)
      if (in_wedge(v, k, p)) return k;
    return kNone;
  }
  std::int8_t side[kCache];
  constexpr std::int8_t kUnknown = 2;
  std::fill(side, side + fan_n_, kUnknown);
  const double qx = p.x - v.x, qy = p.y - v.y;
  auto ray = [&](std::uint32_t k) {
    if (side[k] == kUnknown)
      side[k] = static_cast<std::int8_t>(orient2d_from(f[k].x - v.x, f[k].y - v.y, qx, qy, v, f[k], p));
    return side[k];
  };
  for (std::uint32_t r = 0; r < nw; ++r) {
    bool any = false;
    if (k0 + r < nw) {
      any = true;
      if (ray(k0 + r) >= 0 && ray(k0 + r + 1) <= 0) return k0 + r;
    }
    if (r > 0 && r <= k0) {
      any = true;
      if (ray(k0 - r + 1) <= 0 && ray(k0 - r) >= 0) return k0 - r;
    }
    if (!any) break;
  }
  return kNone;
}

double Decimator::error_in_wedge(const Vec3& v, std::uint32_t k, const Vec3& p) const {
  const Vec3* f = rxyz2_.data() + fan_off_;
  return plane_error(v, plane_through(v, f[k], f[k + 1]), p.x, p.y, p.z);
}

// Wedge to start the search for a sample of star triangle i when collapsing into ring_[j].
std::uint32_t Decimator::start_wedge(std::uint32_t i, std::uint32_t j) const {
  const auto d = ring_n_;
  const std::uint32_t nw = fan_n_ - 1;
  if (!ring_boundary_) {
    const std::uint32_t k = i >= j + 1 ? i - j - 1 : i + d - j - 1;
    if (k == d - 1) return 0;       // triangle (u, v, ring[j+1]): next to wedge 0
    if (k == d - 2) return nw - 1;  // triangle (u, ring[j-1], v): next to the last wedge
    return k;
  }
  if (j == 0) return i == 0 ? 0 : i - 1;
  return i >= nw ? nw - 1 : i;
}

// Error at u alone against the new fan of ring_[j] (ignoring legality); -1 if u is in
// no wedge (the fan folds over). The ray from v through u crosses the middle of the
// fan, so the search starts there and alternates outwards.
double Decimator::lower_bound(VertexId u, std::uint32_t j) {
  build_fan(j);
  if (fan_n_ < 2) return -1;
  const Vec3& v = xyz_[ring_[j]];
  const Vec3& p = xyz_[u];
  const Vec3* f = rxyz2_.data() + fan_off_;
  const double qx = p.x - v.x, qy = p.y - v.y;
  auto side = [&](std::uint32_t k) { return orient2d_from(f[k].x - v.x, f[k].y - v.y, qx, qy, v, f[k], p); };
  const std::uint32_t nw = fan_n_ - 1, mid = (nw - 1) / 2;
  std::uint32_t k = kNone;
  // Wedges mid, mid+1, mid-1, mid+2, ...: the up-scan keeps its lower ray's side, the
  // down-scan its upper ray's side, so each step costs one orientation.
  int up_lo = side(mid), down_hi = up_lo;
  for (std::uint32_t r = 0; k == kNone && (mid + r < nw || r <= mid); ++r) {
    if (mid + r < nw) {
      const int hi = side(mid + r + 1);
      if (up_lo >= 0 && hi <= 0) k = mid + r;
      up_lo = hi;
    }
    if (k == kNone && r > 0 && r <= mid) {
      const int lo = side(mid - r);
      if (lo >= 0 && down_hi <= 0) k = mid - r;
      down_hi = lo;
    }
  }
  if (k == kNone) return -1;
  const double e = error_in_wedge(v, k, p);
  return e <= eps_ ? e : -1;
}

// Cheap lower bound of u's best collapse: the error at u alone against each new fan,
// without the legality checks (a lower bound over a superset of the legal targets).
bool Decimator::cheap_key(VertexId u, double* err, double* len2) {
  if (!candidate_targets(u)) return false;
  const Vec3& p = xyz_[u];
  bool found = false;
  double be = kInf, bl = kInf;
  for (const std::uint32_t j : cand_) {
    const double e = lower_bound(u, j);
    if (e < 0) continue;
    const double l = dist2(p, xyz_[ring_[j]]);
    if (!found || e < be || (e == be && l < bl)) {
      found = true;
      be = e;
      bl = l;
    }
  }
  *err = be;
  *len2 = bl;
  return found;
}

// Link condition for u -> ring_[j] (ring_ is u's): u and v share exactly the
// apexes of the collapsing triangles, v's valence stays bounded, and the new
// constrained edge of a link does not land on an edge that is already constrained.
bool Decimator::link_ok(VertexId u, std::uint32_t j) {
  const auto d = ring_n_;
  const VertexId v = ring_[j];
  const std::uint32_t expected = ring_boundary_ ? 1 : 2;
  std::uint32_t common = 0, valence = 0;
  const HalfEdgeId start = out_[v];
  HalfEdgeId h = start;
  for (;;) {
    const VertexId w = org_[next(h)];
    ++valence;
    if (w != u && in_ring(w)) ++common;
    const HalfEdgeId p = prev(h);
    const HalfEdgeId t = twn_[p];
    if (t == kNone) {
      const VertexId x = org_[p];
      ++valence;
      if (x != u && in_ring(x)) ++common;
      break;
    }
    h = t;
    if (h == start) break;
  }
  if (common != expected) return false;
  // v loses u and keeps the shared apexes: it gains d - 1 - expected neighbours.
  if (!locked_[v] && valence + d - 2 - expected > kMaxValence) return false;
  if (c0_ != kNone) {
    const std::uint32_t other = j == c0_ ? c1_ : c0_;
    HalfEdgeId outer = kNone;
    if (!ring_boundary_) {
      if (other == (j + 1) % d)
        outer = next(ring_he_[j]);
      else if (other == (j + d - 1) % d)
        outer = next(ring_he_[(j + d - 1) % d]);
    } else if (j == 0 && other == 1) {
      outer = next(ring_he_[0]);
    } else if (j == d - 1 && other == d - 2) {
      outer = next(ring_he_[d - 2]);
    }
    if (outer != kNone) {
      std::uint8_t f = flg_[outer];
      if (twn_[outer] != kNone) f |= flg_[twn_[outer]];
      if (f & kEdgeConstrained) return false;
    }
  }
  return true;
}

// Every candidate target of u with the error at u alone (legality is checked later,
// only for the targets whose exact cost is needed).
bool Decimator::full_targets(VertexId u) {
  targets_.clear();
  if (!candidate_targets(u)) return false;
  if (link_slot_ != kNone) {
    double offset = 0;
    if (!links_.within(link_slot_, xyz_, eps_, delta_, &offset)) return false;
  }
  const Vec3& p = xyz_[u];
  for (const std::uint32_t j : cand_) {
    const double e = lower_bound(u, j);
    if (e >= 0) targets_.push_back({j, e, dist2(p, xyz_[ring_[j]])});
  }
  return !targets_.empty();
}

// Max error over u and every sample of u's star against the new fan around ring_[j];
// -1 if it exceeds limit. Fills out with the new wedge of each sample.
double Decimator::exact_cost(VertexId u, std::uint32_t j, double limit, std::vector<Assign>& out) {
  out.clear();
  build_fan(j);
  const std::uint32_t nw = fan_n_ - 1;
  const Vec3 v = xyz_[ring_[j]];
  const Vec3* f = rxyz2_.data() + fan_off_;
  if (rays_.size() < fan_n_) {
    rays_.resize(2 * fan_n_);
    planes_.resize(2 * fan_n_);
  }
  Vec3* r = rays_.data();
  Plane* planes = planes_.data();
  for (std::uint32_t k = 0; k < fan_n_; ++k) r[k] = {f[k].x - v.x, f[k].y - v.y, f[k].z - v.z};
  for (std::uint32_t k = 0; k < nw; ++k) {
    const Vec3& d1 = r[k];
    const Vec3& d2 = r[k + 1];
    const double det = d1.x * d2.y - d2.x * d1.y;
    planes[k] = {(d1.z * d2.y - d2.z * d1.y) / det, (d1.x * d2.z - d2.x * d1.z) / det};
  }
  // Side of ray k for the point p (q = p - v).
  auto side = [&](std::uint32_t k, double qx, double qy, const Vec3& p) {
    return orient2d_from(r[k].x, r[k].y, qx, qy, v, f[k], p);
  };
  // The wedge holding p, scanning from wedge `from` towards wedge `to`, one ray per
  // step; kNone if none of them holds p. Seen from v, a sample of star triangle
  // (u, r_i, r_i+1) lies between ray r_i (or r_i+1) and the direction of u, so the scan
  // from the wedge that replaces its triangle towards u's wedge finds it (the full
  // search below is only a fallback).
  auto scan = [&](std::uint32_t from, std::uint32_t to, double qx, double qy,
                  const Vec3& p) -> std::uint32_t {
    if (from <= to) {
      int lo = side(from, qx, qy, p);
      for (std::uint32_t k = from; k <= to; ++k) {
        const int hi = side(k + 1, qx, qy, p);
        if (lo >= 0 && hi <= 0) return k;
        lo = hi;
      }
    } else {
      int hi = side(from + 1, qx, qy, p);
      for (std::uint32_t k = from;; --k) {
        const int lo = side(k, qx, qy, p);
        if (lo >= 0 && hi <= 0) return k;
        hi = lo;
        if (k == to) break;
      }
    }
    return kNone;
  };
  const Vec3& pu = xyz_[u];
  const std::uint32_t ku = locate(v, pu, (nw - 1) / 2);
  if (ku == kNone) return -1;
  double worst = std::abs(pu.z - (v.z + planes[ku].a * (pu.x - v.x) + planes[ku].b * (pu.y - v.y)));
  if (!(worst <= limit)) return -1;
  out.push_back({u, ku, static_cast<float>(worst)});
  const std::uint32_t d = ring_n_;
  const std::uint32_t m = ring_boundary_ ? d - 1 : d;
  // Each range starts with its triangle's worst sample: try those first, so that a
  // collapse that fails usually fails after a handful of samples.
  for (int pass = 0; pass < 2; ++pass)
    for (std::uint32_t i = 0; i < m; ++i) {
      const TriangleId t = rtri2_[i];
      const std::uint32_t count = scnt_[t];
      if (count == 0) continue;
      const VertexId* samples = sbuf_.get() + sbeg_[t];
      const std::uint32_t k0 = start_wedge(i, j);
      for (std::uint32_t si = pass == 0 ? 0 : 1; si < (pass == 0 ? 1 : count); ++si) {
        const VertexId id = samples[si];
        const Vec3& p = xyz_[id];
        const double qx = p.x - v.x, qy = p.y - v.y;
        std::uint32_t k = scan(k0, ku, qx, qy, p);
        if (k == kNone) k = locate(v, p, k0);
        if (k == kNone) return -1;
        const double e = std::abs(p.z - (v.z + planes[k].a * qx + planes[k].b * qy));
        if (!(e <= limit)) return -1;
        worst = std::max(worst, e);
        out.push_back({id, k, static_cast<float>(e)});
      }
    }
  return worst;
}

// ---- the greedy loop ------------------------------------------------------------

std::uint32_t Decimator::band(double err) const {
  return std::min(kBands, static_cast<std::uint32_t>(err * band_scale_));
}

// Queue bucket: band 0 by length class, then bands 1.. kBands.
std::uint32_t Decimator::bucket(double err, double len2) const {
  const std::uint32_t b = band(err);
  if (b > 0) return kLengthClasses - 1 + b;
  const double ratio = len2 / min_len2_;
  const int cls = ratio > 1 ? static_cast<int>(std::log2(ratio) / 2) : 0;
  return static_cast<std::uint32_t>(std::min<int>(cls, kLengthClasses - 1));
}

void Decimator::evaluate(VertexId u) {
  target_[u] = kNoTarget;
  double e = 0, l = 0;
  if (cheap_key(u, &e, &l))
    queue_set(u, e, l);
  else
    queue_remove(u);
}

// u is at the top of the queue. Either collapses it (true), or re-queues it at its true
// cost (its key was a lower bound or stale), or drops it when it has no legal collapse.
bool Decimator::pop_and_collapse(VertexId u) {
  const std::uint32_t popped = banded_ ? buckets_.band_of(u) : 0;
  const std::uint32_t popped_band = popped < kLengthClasses ? 0 : popped - (kLengthClasses - 1);
  const bool placeholder = target_[u] == kPlaceholder;
  if (placeholder) target_[u] = kNoTarget;
  if (target_[u] != kNoTarget) {
    // The key is u's exact cost into its neighbour target_[u] (a ring index: u's star,
    // and so its ring's order, has not changed since); only the link condition (which
    // depends on v's ring) needs checking again.
    const std::uint32_t j = target_[u];
    target_[u] = kNoTarget;
    if (candidate_targets(u)) {
      if (std::find(cand_.begin(), cand_.end(), j) != cand_.end()) {
        if (link_ok(u, j) && exact_cost(u, j, kInf, assign_) >= 0) {
          collapse(u, j, assign_);
          return true;
        }
      }
    }
  }
  if (!full_targets(u)) {
    queue_remove(u);
    return false;
  }
  std::sort(targets_.begin(), targets_.end(), [&](const Target& a, const Target& b) {
    if (a.lb != b.lb) return a.lb < b.lb;
    if (a.len2 != b.len2) return a.len2 < b.len2;
    return ring_[a.j] < ring_[b.j];
  });
  bool found = false;
  double be = 0, bl = 0;
  std::uint32_t bj = 0;
  for (const Target& t : targets_) {
    // The queue orders by band, so a target can only win if it could land in a lower band.
    if (found && (banded_ ? band(t.lb) >= band(be) : (t.lb > be || (t.lb == be && t.len2 >= bl)))) break;
    // The fan test first: it fails far more often (folds, collinear grid posts) and
    // reads only the ring; the link condition walks v's star.
    build_fan(t.j);
    if (!fan_ccw(xyz_[ring_[t.j]]) || !link_ok(u, t.j)) continue;
    // Once a target is found, another one only matters if it reaches a lower band: its
    // check stops at the first sample that rules that out (lists start with the worst).
    double limit = eps_;
    if (found) limit = banded_ ? std::nextafter(band(be) / band_scale_, 0.0) : be;
    const double c = exact_cost(u, t.j, limit, assign_);
    if (c < 0) continue;
    if (!found || c < be || (c == be && t.len2 < bl)) {
      found = true;
      be = c;
      bl = t.len2;
      bj = t.j;
      std::swap(assign_, best_assign_);
    }
  }
  if (!found) {
    queue_remove(u);
    return false;
  }
  // Collapse now if u still comes first: its bucket did not rise, or only its error band
  // rose and by at most kSlackBands (not from a placeholder key, which says nothing of
  // u's band); otherwise it goes back to its bucket.
  bool now = false;
  if (banded_) {
    const std::uint32_t want = bucket(be, bl);
    now = want <= popped || (!placeholder && band(be) > 0 && band(be) <= popped_band + kSlackBands);
    if (!now) buckets_.set(u, want);
  } else {
    heap_.set(u, be, bl);
  }
  if (!now && queue_top() != u) {
    if (bj < kPlaceholder) target_[u] = static_cast<std::uint8_t>(bj);
    return false;
  }
  build_fan(bj);
  collapse(u, bj, best_assign_);
  return true;
}

void Decimator::fix_out(VertexId x, HalfEdgeId hint) {
  // Rotate clockwise to the boundary so that a counter-clockwise walk from out_[x]
  // visits the whole fan.
  HalfEdgeId h = hint;
  for (;;) {
    const HalfEdgeId t = twn_[h];
    if (t == kNone) break;
    h = next(t);
    if (h == hint) break;
  }
  out_[x] = h;
}

// Collapses u into ring_[j]; the fan must be that of j, assign its samples' wedges.
void Decimator::collapse(VertexId u, std::uint32_t j, const std::vector<Assign>& assign) {
  const auto d = ring_n_;
  const std::uint32_t m = ring_boundary_ ? d - 1 : d;
  const VertexId v = ring_[j];
  HalfEdgeId h_uv = kNone, h_vu = kNone;
  std::uint32_t del1 = kNone, del2 = kNone;
  if (!ring_boundary_) {
    del1 = j;
    del2 = (j + d - 1) % d;
    h_uv = ring_he_[del1];
    h_vu = prev(ring_he_[del2]);
  } else if (j == 0) {
    del1 = 0;
    h_uv = ring_he_[0];
  } else {
    del2 = d - 2;
    h_vu = prev(ring_he_[del2]);
  }
  if (link_slot_ != kNone) {
    double offset = 0;
    links_.within(link_slot_, xyz_, kInf, kInf, &offset);
    max_offset_ = std::max(max_offset_, offset);
    links_.remove(link_slot_);
  }
  // The removed triangles' ranges become garbage; the others are rewritten.
  for (const std::uint32_t i : {del1, del2})
    if (i != kNone) scnt_[rtri2_[i]] = 0;
  ++slive_;  // u joins the samples
  store_samples(assign, std::span<const TriangleId>(rtri2_.data() + fan_off_, fan_n_ - 1));

  // The two edges of a removed triangle that do not contain u-v become one edge; it
  // keeps the flags of both (a link edge u-w that becomes w-v stays constrained).
  auto join = [&](HalfEdgeId x, HalfEdgeId y, std::uint8_t f) {
    if (x != kNone) f |= flg_[x];
    if (y != kNone) f |= flg_[y];
    if (x != kNone) {
      twn_[x] = y;
      flg_[x] = f;
    }
    if (y != kNone) {
      twn_[y] = x;
      flg_[y] = f;
    }
  };
  VertexId a = kNone, b = kNone;
  HalfEdgeId hint_a = kNone, hint_b = kNone;
  if (h_uv != kNone) {
    const HalfEdgeId n1 = next(h_uv), p1 = prev(h_uv);  // v->a, a->u
    const HalfEdgeId x = twn_[n1], y = twn_[p1];        // a->v outside, u->a in the star
    a = org_[p1];
    join(x, y, flg_[n1] | flg_[p1]);
    hint_a = x != kNone ? x : next(y);
    dead_[h_uv / 3] = 1;
  }
  if (h_vu != kNone) {
    const HalfEdgeId n2 = next(h_vu), p2 = prev(h_vu);  // u->b, b->v
    const HalfEdgeId z = twn_[n2], w = twn_[p2];        // b->u in the star, v->b outside
    b = org_[p2];
    join(z, w, flg_[n2] | flg_[p2]);
    hint_b = z != kNone ? z : next(w);
    dead_[h_vu / 3] = 1;
  }
  HalfEdgeId hint_v = kNone;
  for (std::uint32_t i = 0; i < m; ++i)
    if (i != del1 && i != del2) {
      org_[ring_he_[i]] = v;
      hint_v = ring_he_[i];
    }
  fix_out(v, hint_v);
  if (a != kNone) fix_out(a, hint_a);
  if (b != kNone) fix_out(b, hint_b);
  retire(u);
}

// u has left the surface (its star is rewired): the stars of all its former
// neighbours (ring_) changed. Queued ones keep their (now stale) keys and are re-derived
// when they reach the top; the others may have become collapsible and get a fresh
// lower bound.
void Decimator::retire(VertexId u) {
  alive_[u] = 0;
  out_[u] = kNone;
  --live_;
  queue_remove(u);
  ring_copy_.assign(ring_.begin(), ring_.begin() + ring_n_);
  for (const VertexId w : ring_copy_) {
    target_[w] = kNoTarget;
    if (!queue_contains(w)) evaluate(w);
  }
}

// Removes outline vertex u (kept from ordinary collapses) by a collapse along the
// outline into its better outline neighbour, if that is legal and within eps. u's two
// outline neighbours and u are exactly collinear (a tile border line), so the outline
// does not change; the collapse is checked like any other (fan orientation and shape,
// link condition, every sample of u's star re-measured).
bool Decimator::force_remove(VertexId u) {
  if (!alive_[u] || out_[u] == kNone) return false;
  if (!gather_ring(u) || ring_n_ < 3) return false;
  const std::uint32_t d = ring_n_;
  if (orient2d_filtered(xyz_[ring_[0]], xyz_[u], xyz_[ring_[d - 1]]) != 0) return false;
  for (std::uint32_t i = 0; i < d; ++i)
    if (ring_flag_[i] & kEdgeConstrained) return false;
  if (links_.on_chain(u)) return false;
  cand_.clear();
  link_slot_ = kNone;
  c0_ = c1_ = kNone;
  double be = kInf;
  std::uint32_t bj = kNone;
  for (const std::uint32_t j : {0u, d - 1}) {
    build_fan(j);
    if (!fan_ccw(xyz_[ring_[j]]) || !link_ok(u, j)) continue;
    const double c = exact_cost(u, j, bj == kNone ? eps_ : std::nextafter(be, 0.0), assign_);
    if (c < 0) continue;
    be = c;
    bj = j;
    std::swap(assign_, best_assign_);
  }
  if (bj == kNone) return remove_by_ears(u);
  build_fan(bj);
  collapse(u, bj, best_assign_);
  return true;
}

// Whether a and b are joined by an edge (a walk around a's star).
bool Decimator::edge_exists(VertexId a, VertexId b) const {
  const HalfEdgeId start = out_[a];
  HalfEdgeId h = start;
  for (;;) {
    if (org_[next(h)] == b) return true;
    const HalfEdgeId p = prev(h);
    if (org_[p] == b) return true;
    const HalfEdgeId t = twn_[p];
    if (t == kNone) return false;
    h = t;
    if (h == start) return false;
  }
}

// ear_pool_ = u and the samples of its star's triangles (ring_he_, from gather_ring).
void Decimator::gather_star_samples(VertexId u) {
  ear_pool_.clear();
  ear_pool_.push_back({u, 0, 0});
  for (std::uint32_t i = 0; i + 1 < ring_n_; ++i) {
    const TriangleId t = ring_he_[i] / 3;
    for (std::uint32_t si = 0; si < scnt_[t]; ++si) ear_pool_.push_back({sbuf_[sbeg_[t] + si], 0, 0});
  }
}

// Max error over ear_pool_'s samples inside (closed) triangle A B C; -1 if above limit.
double Decimator::pool_error(const Vec3& A, const Vec3& B, const Vec3& C, double limit) const {
  const Plane pl = plane_through(A, B, C);
  double worst = 0;
  for (const Assign& s : ear_pool_) {
    const Vec3& X = xyz_[s.p];
    if (orient2d_filtered(A, B, X) < 0 || orient2d_filtered(B, C, X) < 0 || orient2d_filtered(C, A, X) < 0)
      continue;
    const double e = plane_error(A, pl, X.x, X.y, X.z);
    if (!(e <= limit)) return -1.0;
    worst = std::max(worst, e);
  }
  return worst;
}

// The triangulation of u's star polygon ring_[0..d-1] (closed by the outline edge
// through u) whose worst sample error is least, over every triangulation with
// well-shaped counter-clockwise triangles, no vertex of the polygon in or on a triangle,
// and new diagonals that cross no polygon edge and are not mesh edges yet: interval
// dynamic programming, O(d^3) triangles, each checked once against the star's samples.
// Ties go to the lowest apex, so the result is deterministic. Fills ear_tris_ and
// ear_keep_ as the ear clipping does; false if none stays within eps (or d is large).
bool Decimator::star_by_min_max(VertexId u) {
  const std::uint32_t d = ring_n_;
  constexpr std::uint32_t kMaxDegree = 16;  // 560 triangles at most
  if (d < 3 || d > kMaxDegree) return false;
  auto P = [&](std::uint32_t i) -> const Vec3& { return xyz_[ring_[i]]; };
  gather_star_samples(u);
  const auto proper_cross = [](const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& e) {
    const int o1 = orient2d_filtered(a, b, c), o2 = orient2d_filtered(a, b, e);
    const int o3 = orient2d_filtered(c, e, a), o4 = orient2d_filtered(c, e, b);
    return o1 * o2 < 0 && o3 * o4 < 0;
  };
  // A diagonal i-j (i < j, not a polygon edge, not the closing edge) is usable.
  std::vector<std::int8_t> diag(std::size_t(d) * d, -1);
  const auto diagonal_ok = [&](std::uint32_t i, std::uint32_t j) {
    if (j == i + 1 || (i == 0 && j == d - 1)) return true;
    std::int8_t& c = diag[std::size_t(i) * d + j];
    if (c < 0) {
      bool ok = !edge_exists(ring_[i], ring_[j]);
      for (std::uint32_t e = 0; e < d && ok; ++e) {
        const std::uint32_t f = (e + 1) % d;
        if (e == i || e == j || f == i || f == j) continue;
        ok = !proper_cross(P(i), P(j), P(e), P(f));
      }
      c = ok ? 1 : 0;
    }
    return c == 1;
  };
  const auto tri_error = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, double limit) {
    const Vec3 &A = P(a), &B = P(b), &C = P(c);
    if (orient2d_filtered(A, B, C) <= 0 || !well_shaped(A, B, C)) return -1.0;
    for (std::uint32_t x = 0; x < d; ++x) {
      if (x == a || x == b || x == c) continue;
      const Vec3& X = P(x);
      if (orient2d_filtered(A, B, X) >= 0 && orient2d_filtered(B, C, X) >= 0 &&
          orient2d_filtered(C, A, X) >= 0)
        return -1.0;
    }
    return pool_error(A, B, C, limit);
  };
  // best[i][j]: least worst error of the sub-polygon i..j (kInf: none); apex[i][j].
  std::vector<double> best(std::size_t(d) * d, kInf);
  std::vector<std::uint32_t> apex(std::size_t(d) * d, kNone);
  const auto at = [&](std::uint32_t i, std::uint32_t j) { return std::size_t(i) * d + j; };
  for (std::uint32_t i = 0; i + 1 < d; ++i) best[at(i, i + 1)] = 0;
  for (std::uint32_t len = 2; len < d; ++len)
    for (std::uint32_t i = 0; i + len < d; ++i) {
      const std::uint32_t j = i + len;
      if (!diagonal_ok(i, j)) continue;
      for (std::uint32_t k = i + 1; k < j; ++k) {
        const double sub = std::max(best[at(i, k)], best[at(k, j)]);
        if (!(sub <= eps_) || !(sub < best[at(i, j)])) continue;
        const double e =
            tri_error(i, k, j, best[at(i, j)] < kInf ? std::nextafter(best[at(i, j)], 0.0) : eps_);
        if (e < 0) continue;
        const double w = std::max(sub, e);
        if (w < best[at(i, j)]) {
          best[at(i, j)] = w;
          apex[at(i, j)] = k;
        }
      }
    }
  if (!(best[at(0, d - 1)] <= eps_)) return false;
  ear_tris_.clear();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> todo{{0, d - 1}};
  while (!todo.empty()) {
    const auto [i, j] = todo.back();
    todo.pop_back();
    if (j < i + 2) continue;
    const std::uint32_t k = apex[at(i, j)];
    ear_tris_.push_back({i, k, j});
    todo.push_back({k, j});
    todo.push_back({i, k});
  }
  // Each sample goes to the first triangle holding it (closed: one on a diagonal is
  // exact in both).
  ear_keep_.clear();
  for (const Assign& s : ear_pool_) {
    const Vec3& X = xyz_[s.p];
    for (std::uint32_t k = 0; k < ear_tris_.size(); ++k) {
      const Vec3 &A = P(ear_tris_[k][0]), &B = P(ear_tris_[k][1]), &C = P(ear_tris_[k][2]);
      if (orient2d_filtered(A, B, X) >= 0 && orient2d_filtered(B, C, X) >= 0 &&
          orient2d_filtered(C, A, X) >= 0) {
        ear_keep_.push_back({s.p, k, 0});
        break;
      }
    }
  }
  return ear_keep_.size() == ear_pool_.size();
}

// Vertex removal for an outline vertex u whose collapses fold or exceed eps: u's star
// (ring_ from gather_ring, a boundary fan) is replaced by an ear-clipping triangulation
// of the polygon ring_[0..d-1], closed by the straight outline edge through u. Every
// simple polygon has an ear, so only shape, existing edges and eps can stop it; the
// ear cut at each step is the one whose samples fit best (smallest max error, then the
// lowest position: deterministic). The samples of the star and u are assigned to the
// ears holding them; nothing changes unless all of them stay within eps.
bool Decimator::remove_by_ears(VertexId u) {
  const std::uint32_t d = ring_n_;
  const std::uint32_t nt = d - 1;                         // star triangles (u, ring_[i], ring_[i+1])
  if (edge_exists(ring_[0], ring_[d - 1])) return false;  // the closing edge would be doubled
  gather_star_samples(u);
  ear_poly_.resize(d);
  for (std::uint32_t i = 0; i < d; ++i) ear_poly_[i] = i;
  ear_tris_.clear();
  ear_keep_.clear();
  auto P = [&](std::uint32_t i) -> const Vec3& { return xyz_[ring_[i]]; };
  // Max error over the pool's samples inside (closed) triangle a b c; -1 if above limit.
  auto ear_error = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, double limit) {
    return pool_error(P(a), P(b), P(c), limit);
  };
  bool greedy = true;
  while (ear_poly_.size() > 3) {
    const std::size_t m = ear_poly_.size();
    std::size_t best = m;
    double best_e = eps_;
    for (std::size_t k = 0; k < m; ++k) {
      const std::uint32_t a = ear_poly_[(k + m - 1) % m], b = ear_poly_[k], c = ear_poly_[(k + 1) % m];
      if (!well_shaped(P(a), P(b), P(c))) continue;
      bool empty = true;
      for (std::size_t q = 0; q < m && empty; ++q) {
        const std::uint32_t x = ear_poly_[q];
        if (x == a || x == b || x == c) continue;
        empty = orient2d_filtered(P(a), P(b), P(x)) < 0 || orient2d_filtered(P(b), P(c), P(x)) < 0 ||
                orient2d_filtered(P(c), P(a), P(x)) < 0;
      }
      if (!empty) continue;
      // The diagonal a-c must be new (it is not a polygon edge: m > 3).
      if (edge_exists(ring_[a], ring_[c])) continue;
      const double e = ear_error(a, b, c, best == m ? eps_ : std::nextafter(best_e, 0.0));
      if (e < 0) continue;
      best = k;
      best_e = e;
    }
    if (best == m) {
      greedy = false;
      break;
    }
    const std::uint32_t a = ear_poly_[(best + m - 1) % m], b = ear_poly_[best], c = ear_poly_[(best + 1) % m];
    // The ear takes the samples inside it (closed: one on the diagonal is exact there).
    const std::uint32_t k = static_cast<std::uint32_t>(ear_tris_.size());
    ear_tris_.push_back({a, b, c});
    const Vec3 &A = P(a), &B = P(b), &C = P(c);
    std::size_t w = 0;
    for (std::size_t i = 0; i < ear_pool_.size(); ++i) {
      const Vec3& X = xyz_[ear_pool_[i].p];
      if (orient2d_filtered(A, B, X) >= 0 && orient2d_filtered(B, C, X) >= 0 &&
          orient2d_filtered(C, A, X) >= 0)
        ear_keep_.push_back({ear_pool_[i].p, k, 0});
      else
        ear_pool_[w++] = ear_pool_[i];
    }
    ear_pool_.resize(w);
    ear_poly_.erase(ear_poly_.begin() + static_cast<std::ptrdiff_t>(best));
  }
  if (greedy) {
    const std::uint32_t a = ear_poly_[0], b = ear_poly_[1], c = ear_poly_[2];
    greedy = well_shaped(P(a), P(b), P(c)) && ear_error(a, b, c, eps_) >= 0;
    if (greedy) {
      const std::uint32_t k = static_cast<std::uint32_t>(ear_tris_.size());
      ear_tris_.push_back({a, b, c});
      for (const Assign& s : ear_pool_) ear_keep_.push_back({s.p, k, 0});
    }
  }
  // The greedy choice of ears can lead where no ear is left within eps while another
  // triangulation of the star fits: try them all (min-max error over the diagonals).
  // TNM_TEST_EARS_ONLY=1 leaves it out (the test that it saves vetoes).
  const char* env = std::getenv("TNM_TEST_EARS_ONLY");  // read here only: a rare path
  const bool ears_only = env && std::string(env) == "1";
  if (!greedy && (ears_only || !star_by_min_max(u))) return false;
  // Errors for the sample store (worst first per triangle), one plane per ear.
  ear_planes_.clear();
  for (const auto& t : ear_tris_) ear_planes_.push_back(plane_through(P(t[0]), P(t[1]), P(t[2])));
  for (Assign& s : ear_keep_) {
    const Vec3& X = xyz_[s.p];
    s.e = static_cast<float>(plane_error(P(ear_tris_[s.k][0]), ear_planes_[s.k], X.x, X.y, X.z));
  }

  // Rewire: the d - 2 ears take the first d - 2 star slots, the last slot dies. Outer
  // polygon edges ring_[i] -> ring_[i+1] keep their outside twins and flags; the closing
  // edge ring_[d-1] -> ring_[0] is on the outline with the flags of u's two outline edges.
  auto& outer_twin = ear_outer_twin_;
  auto& outer_flag = ear_outer_flag_;
  auto& slot = ear_slot_;
  outer_twin.resize(nt);
  outer_flag.resize(nt);
  slot.resize(nt);
  for (std::uint32_t i = 0; i < nt; ++i) {
    const HalfEdgeId e = next(ring_he_[i]);
    outer_twin[i] = twn_[e];
    outer_flag[i] = flg_[e];
    slot[i] = ring_he_[i] / 3;
  }
  const std::uint8_t closing_flag =
      static_cast<std::uint8_t>((flg_[ring_he_[0]] | flg_[prev(ring_he_[nt - 1])]) & ~kEdgeConstrained);
  auto& diagonals = ear_diagonals_;
  diagonals.clear();
  for (std::uint32_t k = 0; k < ear_tris_.size(); ++k) {
    const TriangleId t = slot[k];
    const auto& tri = ear_tris_[k];
    for (int i = 0; i < 3; ++i) {
      const HalfEdgeId h = 3 * t + i;
      const std::uint32_t a = tri[i], b = tri[(i + 1) % 3];
      org_[h] = ring_[a];
      if (b == a + 1) {  // polygon edge i = a
        twn_[h] = outer_twin[a];
        flg_[h] = outer_flag[a];
        if (outer_twin[a] != kNone) twn_[outer_twin[a]] = h;
      } else if (a == d - 1 && b == 0) {
        twn_[h] = kNone;
        flg_[h] = closing_flag;
      } else {
        flg_[h] = 0;
        twn_[h] = kNone;
        diagonals.push_back({(static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b), h});
      }
    }
  }
  std::sort(diagonals.begin(), diagonals.end());
  for (std::size_t i = 0; i + 1 < diagonals.size(); i += 2) {
    twn_[diagonals[i].second] = diagonals[i + 1].second;
    twn_[diagonals[i + 1].second] = diagonals[i].second;
  }
  const TriangleId gone = slot[nt - 1];
  dead_[gone] = 1;
  scnt_[gone] = 0;
  ++slive_;  // u joins the samples
  store_samples(ear_keep_, std::span<const TriangleId>(slot.data(), ear_tris_.size()));
  for (std::uint32_t k = 0; k < ear_tris_.size(); ++k)
    for (int i = 0; i < 3; ++i) fix_out(org_[3 * slot[k] + i], 3 * slot[k] + i);
  retire(u);
  return true;
}

LevelOutcome Decimator::run_level(double eps, double delta, std::size_t target_vertices,
                                  std::span<const VertexId> force) {
  LevelOutcome out;
  eps_ = eps;
  delta_ = delta;
  max_offset_ = 0;
  banded_ = std::isfinite(eps);
  band_scale_ = eps > 0 && banded_ ? kBands / eps : 0;
  const std::size_t n = xyz_.size();
  if (banded_)
    buckets_.reset(n, kLengthClasses + kBands);
  else
    heap_.reset(n);
  std::fill(target_.begin(), target_.end(), kNoTarget);
  // Forced removals first, while the mesh around them is still the finer level's; the
  // keys they set for their neighbours are recomputed by the loop below. One that fails
  // is tried again after the others, until a pass removes nothing: interpolation is not
  // monotone, so a sample between u and a neighbour that goes later can be out of eps
  // while that neighbour stays and within eps once it is gone (the border keep-set
  // only promises the error of its final chords).
  // Removes what it can of `pending`, in passes until one removes nothing; returns the rest.
  const auto remove_all = [&](std::vector<VertexId> pending) {
    std::vector<VertexId> failed;
    for (;;) {
      failed.clear();
      for (const VertexId u : pending) {
        if (force_remove(u))
          ++out.collapses;
        else
          failed.push_back(u);
      }
      if (failed.size() == pending.size()) return failed;
      pending.swap(failed);
    }
  };
  out.vetoed = remove_all(std::vector<VertexId>(force.begin(), force.end()));
  if (!force.empty()) {
    if (banded_)
      buckets_.reset(n, kLengthClasses + kBands);
    else
      heap_.reset(n);
    std::fill(target_.begin(), target_.end(), kNoTarget);
  }
  // On the first level nearly every vertex goes in the first sweep of the lowest
  // bucket, and its full evaluation at the top repeats what a lower bound here would
  // compute: every unlocked vertex starts there with a placeholder key (0 is a lower
  // bound of any cost), re-queued at its true cost when it reaches the top. On coarser
  // levels most vertices stay, and a lower bound is far cheaper than their full cost.
  const bool placeholders = banded_ && levels_run_ == 0;
  for (std::size_t v = 0; v < n; ++v) {
    if (placeholders) {
      if (alive_[v] && !locked_[v]) {
        buckets_.set(static_cast<VertexId>(v), 0);
        target_[v] = kPlaceholder;
      }
      continue;
    }
    double e = 0, l = 0;
    if (!alive_[v] || !cheap_key(static_cast<VertexId>(v), &e, &l)) continue;
    if (banded_)
      buckets_.set(static_cast<VertexId>(v), bucket(e, l));
    else
      heap_.append(static_cast<VertexId>(v), e, l);
  }
  ++levels_run_;
  if (!banded_) heap_.heapify();
  // No sweep is needed afterwards: a collapse u -> v changes the link condition only
  // of collapses out of u's former neighbours (re-evaluated) or into v (which gains
  // neighbours, so those only get harder). The apexes a, b lose one neighbour, which can
  // lift the valence bound for a collapse into them from outside u's ring; those few
  // are left to the next level.
  while (!queue_empty() && !(target_vertices != 0 && live_ <= target_vertices))
    if (pop_and_collapse(queue_top())) ++out.collapses;
  // The forced removals that failed on the finer mesh are tried again on this level's
  // (until a pass removes nothing). There the failure is often only the shape bound:
  // scattered samples a few millimetres beside the border leave no apex a triangle on
  // the new border chord can use, and the level's collapses have taken most of them away.
  // A removal that fails changes nothing (a tile that keeps its build after its own
  // vetoes relies on it): collapsing those samples first, whatever the outcome, is not
  // an option. TNM_TEST_NO_LATE_REMOVALS=1 leaves this out (tests that need vetoes).
  const char* no_late = out.vetoed.empty() ? nullptr : std::getenv("TNM_TEST_NO_LATE_REMOVALS");
  if (!out.vetoed.empty() && !(no_late && std::string(no_late) == "1"))
    out.vetoed = remove_all(std::move(out.vetoed));
  buckets_.reset(0, 1);
  heap_.reset(0);
  out.flips = restore_delaunay();
  const SampleErrors se = sample_errors();
  out.max_error = se.max;
  out.rmse = se.rmse;
  out.max_link_offset = max_offset_;
  return out;
}

// ---- Delaunay flips -------------------------------------------------------------

std::size_t Decimator::restore_delaunay() {
  const std::size_t nh = org_.size();
  flip_queued_.assign((nh + 63) / 64, 0);
  flip_stack_.clear();
  for (HalfEdgeId h = 0; h < nh; ++h)
    if (!dead_[h / 3] && twn_[h] != kNone && h < twn_[h] && !(flg_[h] & kEdgeConstrained)) {
      flip_stack_.push_back(h);
      set_queued(h, true);
    }
  // Pop from the back of a stack seeded in reverse so edges are tried in id order.
  std::reverse(flip_stack_.begin(), flip_stack_.end());
  std::size_t flips = 0;
  while (!flip_stack_.empty()) {
    const HalfEdgeId h = flip_stack_.back();
    flip_stack_.pop_back();
    set_queued(h, false);
    if (try_flip(h)) ++flips;
  }
  return flips;
}

// Flips interior unconstrained edge h (p->q, triangles (p,q,r) and (q,p,s)) into r-s if
// s is strictly inside the circle through p, q, r and every sample of the two
// triangles stays within eps. Terminates: each flip is a Lawson (Delaunay) improvement.
bool Decimator::try_flip(HalfEdgeId h) {
  if (dead_[h / 3]) return false;
  const HalfEdgeId g = twn_[h];
  if (g == kNone || ((flg_[h] | flg_[g]) & kEdgeConstrained)) return false;
  const HalfEdgeId a1 = next(h), a2 = prev(h), b1 = next(g), b2 = prev(g);
  const VertexId p = org_[h], q = org_[a1], r = org_[a2], s = org_[b2];
  const Vec3 &P = xyz_[p], &Q = xyz_[q], &R = xyz_[r], &S = xyz_[s];
  if (incircle_filtered(P, Q, R, S) <= 0) return false;
  if (!well_shaped(S, Q, R) || !well_shaped(R, P, S)) return false;
  const Plane pa = plane_through(S, Q, R), pb = plane_through(R, P, S);
  const TriangleId ta = h / 3, tb = g / 3;
  flip_side_.clear();
  for (const TriangleId t : {ta, tb})
    for (std::uint32_t si = 0; si < scnt_[t]; ++si) {
      const VertexId x = sbuf_[sbeg_[t] + si];
      const Vec3& X = xyz_[x];
      // Left of r->s is the new triangle (s, q, r), right of it (r, p, s).
      const bool left = orient2d_filtered(R, S, X) > 0;
      const double e = left ? std::abs(X.z - (S.z + pa.a * (X.x - S.x) + pa.b * (X.y - S.y)))
                            : std::abs(X.z - (R.z + pb.a * (X.x - R.x) + pb.b * (X.y - R.y)));
      if (!(e <= eps_)) return false;
      flip_side_.push_back({x, left ? 0u : 1u, static_cast<float>(e)});
    }
  const HalfEdgeId ta2 = twn_[a2], tb2 = twn_[b2];
  const std::uint8_t fa2 = flg_[a2], fb2 = flg_[b2], fh = flg_[h], fg = flg_[g];
  // Triangle ta becomes (s, q, r) in slots (h, a1, a2); tb becomes (r, p, s) in (g, b1, b2).
  org_[h] = s;
  twn_[h] = tb2;
  flg_[h] = fb2;
  if (tb2 != kNone) twn_[tb2] = h;
  twn_[a2] = b2;
  flg_[a2] = fh;
  org_[g] = r;
  twn_[g] = ta2;
  flg_[g] = fa2;
  if (ta2 != kNone) twn_[ta2] = g;
  twn_[b2] = a2;
  flg_[b2] = fg;
  if (out_[p] == h) out_[p] = b1;
  if (out_[q] == g) out_[q] = a1;
  if (out_[s] == b2) out_[s] = h;
  if (out_[r] == a2) out_[r] = g;
  const TriangleId sides[2] = {ta, tb};
  store_samples(flip_side_, sides);
  for (const HalfEdgeId e : {a1, h, b1, g}) {
    const HalfEdgeId t = twn_[e];
    if (t == kNone || queued(e) || queued(t) || ((flg_[e] | flg_[t]) & kEdgeConstrained))
      continue;
    flip_stack_.push_back(e);
    set_queued(e, true);
  }
  return true;
}

Decimator::SampleErrors Decimator::sample_errors() const {
  // Summed per triangle, then in triangle order: the same sum for the same surface.
  double worst = 0, sum2 = 0;
  for (TriangleId t = 0; t < dead_.size(); ++t) {
    if (dead_[t] || scnt_[t] == 0) continue;
    const Vec3& o = xyz_[org_[3 * t]];
    const Plane pl = plane_through(o, xyz_[org_[3 * t + 1]], xyz_[org_[3 * t + 2]]);
    double tri2 = 0;
    for (std::uint32_t si = 0; si < scnt_[t]; ++si) {
      const Vec3& p = xyz_[sbuf_[sbeg_[t] + si]];
      const double e = plane_error(o, pl, p.x, p.y, p.z);
      worst = std::max(worst, e);
      tri2 += e * e;
    }
    sum2 += tri2;
  }
  // Every finest vertex counts: a live vertex lies on the surface (error 0).
  const double n = static_cast<double>(slive_ + live_);
  return {worst, n > 0 ? std::sqrt(sum2 / n) : 0};
}

Mesh Decimator::compact_mesh() {
  // The live triangles in order; a triangle's new id is its position there (found by
  // binary search: no per-triangle map at the level's peak memory).
  const std::size_t nt = dead_.size();
  std::vector<TriangleId> live;
  for (std::size_t t = 0; t < nt; ++t)
    if (!dead_[t]) live.push_back(static_cast<TriangleId>(t));
  const auto count = static_cast<TriangleId>(live.size());
  auto new_id = [&](TriangleId t) {
    return static_cast<TriangleId>(std::lower_bound(live.begin(), live.end(), t) - live.begin());
  };
  Mesh mesh;
  auto& o = mesh.origin_array();
  auto& tw = mesh.twin_array();
  auto& f = mesh.flag_array();
  o.resize(3 * static_cast<std::size_t>(count));
  tw.resize(o.size());
  f.resize(o.size());
  for (TriangleId k = 0; k < count; ++k) {
    const std::size_t t = live[k], nt3 = 3 * static_cast<std::size_t>(k);
    for (int i = 0; i < 3; ++i) {
      const std::size_t h = 3 * t + i;
      o[nt3 + i] = org_[h];
      f[nt3 + i] = flg_[h];
      const HalfEdgeId x = twn_[h];
      tw[nt3 + i] = x == kNone ? kNone : 3 * new_id(x / 3) + x % 3;
    }
  }
  for (std::size_t v = 0; v < out_.size(); ++v)
    if (out_[v] != kNone) out_[v] = 3 * new_id(out_[v] / 3) + out_[v] % 3;
  // Copies sized to the level (assigning would keep the finer level's capacity, and a
  // coarser level's scratch then grows on top of the finest level's peak).
  std::vector<VertexId>(o).swap(org_);
  std::vector<HalfEdgeId>(tw).swap(twn_);
  std::vector<std::uint8_t>(f).swap(flg_);
  compact_samples(live);  // ranges in the new triangle order, so triangle t's is live[t]'s
  std::vector<std::uint32_t>().swap(sbeg2_);
  std::vector<std::uint32_t>().swap(scnt2_);
  std::vector<std::uint8_t>(count, 0).swap(dead_);
  return mesh;
}

DecimatorState Decimator::state() const {
  DecimatorState s;
  s.origins = org_;
  s.twins = twn_;
  s.flags = flg_;
  s.live.reserve(live_);
  s.out.reserve(live_);
  for (std::size_t v = 0; v < alive_.size(); ++v)
    if (alive_[v]) {
      s.live.push_back(static_cast<VertexId>(v));
      s.out.push_back(out_[v]);
    }
  s.samples.assign(sbuf_.get(), sbuf_.get() + ssize_);
  s.sample_counts = scnt_;
  s.links = links_.state();
  return s;
}

void Decimator::restore(DecimatorState s) {
  const std::size_t n = xyz_.size(), nh = s.origins.size(), nt = nh / 3;
  std::size_t held = 0;
  for (const std::uint32_t c : s.sample_counts) held += c;
  bool fits = nh % 3 == 0 && s.twins.size() == nh && s.flags.size() == nh && s.out.size() == s.live.size() &&
              s.sample_counts.size() == nt && held == s.samples.size() && held <= n;
  for (std::size_t i = 0; fits && i < s.live.size(); ++i)
    fits = s.live[i] < n && s.out[i] < nh && (i == 0 || s.live[i - 1] < s.live[i]);
  for (std::size_t h = 0; fits && h < nh; ++h) fits = s.origins[h] < n && (s.twins[h] == kNone || s.twins[h] < nh);
  for (std::size_t i = 0; fits && i < held; ++i) fits = s.samples[i] < n;
  if (!fits || !links_.restore(std::move(s.links)))
    throw RuntimeError("decimate: a checkpoint does not fit this finest level");
  org_ = std::move(s.origins);
  twn_ = std::move(s.twins);
  flg_ = std::move(s.flags);
  std::fill(alive_.begin(), alive_.end(), 0);
  std::fill(out_.begin(), out_.end(), kNone);
  for (std::size_t i = 0; i < s.live.size(); ++i) {
    alive_[s.live[i]] = 1;
    out_[s.live[i]] = s.out[i];
  }
  live_ = s.live.size();
  dead_.assign(nt, 0);
  scnt_ = std::move(s.sample_counts);
  sbeg_.resize(nt);
  std::size_t at = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    sbeg_[t] = static_cast<std::uint32_t>(at);
    at += scnt_[t];
  }
  std::copy(s.samples.begin(), s.samples.end(), sbuf_.get());
  ssize_ = held;
  slive_ = held;
  levels_run_ = 1;  // a checkpoint is taken after the first level
}

// Stores the samples of an operation's new triangles (tri_of_k[k] holds those with
// k == k), each range with its worst sample first: in the triangle's old range if they
// fit (memory the check has just read), else in a new range at the end of the buffer.
void Decimator::store_samples(std::span<const Assign> samples, std::span<const TriangleId> tri_of_k) {
  const std::size_t nk = tri_of_k.size();
  worst_.assign(nk, kNone);
  wcount_.assign(nk, 0);
  wpos_.resize(nk);
  for (std::uint32_t i = 0; i < samples.size(); ++i) {
    const std::uint32_t k = samples[i].k;
    ++wcount_[k];
    if (worst_[k] == kNone || samples[i].e > samples[worst_[k]].e) worst_[k] = i;
  }
  auto growth = [&] {
    std::size_t g = 0;
    for (std::size_t k = 0; k < nk; ++k)
      if (wcount_[k] > scnt_[tri_of_k[k]]) g += wcount_[k];
    return g;
  };
  std::size_t grow = growth();
  if (ssize_ + grow > scapacity_) {
    // Full: drop the garbage (live samples never exceed half the capacity, so this frees
    // at least n slots and its O(triangles + samples) cost is amortised). The ranges'
    // spare room goes too, so the growth is counted again. Triangle ids are kept.
    compact_samples({});
    grow = growth();
  }
  std::size_t at = ssize_;
  ssize_ += grow;
  for (std::size_t k = 0; k < nk; ++k) {
    const TriangleId t = tri_of_k[k];
    if (wcount_[k] > scnt_[t]) {
      sbeg_[t] = static_cast<std::uint32_t>(at);
      at += wcount_[k];
    }
    scnt_[t] = wcount_[k];
    wpos_[k] = sbeg_[t] + 1;
  }
  for (std::uint32_t i = 0; i < samples.size(); ++i) {
    const std::uint32_t k = samples[i].k;
    sbuf_[worst_[k] == i ? sbeg_[tri_of_k[k]] : wpos_[k]++] = samples[i].p;
  }
}

// Rewrites the sample buffer with the ranges of order[0], order[1], ... so that
// afterwards triangle i's range is the one order[i] had (no garbage); an empty order
// keeps every triangle's id (ranges updated in place, no per-triangle scratch).
void Decimator::compact_samples(std::span<const TriangleId> order) {
  // The spare buffer keeps its capacity across compactions, so after the first few no
  // fresh memory is touched (allocating anew each time costs page faults).
  std::size_t at = 0;
  if (order.empty()) {
    for (std::size_t t = 0; t < scnt_.size(); ++t) {
      std::copy(sbuf_.get() + sbeg_[t], sbuf_.get() + sbeg_[t] + scnt_[t], sspare_.get() + at);
      sbeg_[t] = static_cast<std::uint32_t>(at);
      at += scnt_[t];
    }
  } else {
    sbeg2_.resize(order.size());
    scnt2_.resize(order.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
      const TriangleId t = order[i];
      sbeg2_[i] = static_cast<std::uint32_t>(at);
      scnt2_[i] = scnt_[t];
      std::copy(sbuf_.get() + sbeg_[t], sbuf_.get() + sbeg_[t] + scnt_[t], sspare_.get() + at);
      at += scnt_[t];
    }
    sbeg_.swap(sbeg2_);
    scnt_.swap(scnt2_);
  }
  ssize_ = at;
  sbuf_.swap(sspare_);
}

}  // namespace tnm
