// Aoi: polygon cleaning, ear-clipping triangulation, Hertel-Mehlhorn convex merge, and
// a grid index of the pieces. Every geometric decision uses the exact orient2d.
#include "export/aoi.hpp"

#include <gdal_priv.h>
#include <ogrsf_frmts.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>

#include "core/error.hpp"
#include "core/log.hpp"
#include "io/crs.hpp"
#include "model/predicates.hpp"

namespace tnm {
namespace {

double signed_area2(const std::vector<Vec2>& r) {
  double a = 0;
  for (std::size_t i = 0, n = r.size(); i < n; ++i) {
    const Vec2 p = r[i], q = r[(i + 1) % n];
    a += (p.x - r[0].x) * (q.y - r[0].y) - (q.x - r[0].x) * (p.y - r[0].y);
  }
  return a;
}

// Drops the closing point, repeated points and straight-angle vertices (until none is
// left), and orients the ring counter-clockwise.
std::vector<Vec2> clean_ring(std::vector<Vec2> r, const std::string& what) {
  for (const Vec2& p : r)
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
      throw InputError(what + ": a ring has a non-finite coordinate");
  if (r.size() >= 2 && r.front() == r.back()) r.pop_back();
  bool changed = true;
  while (changed && r.size() >= 3) {
    changed = false;
    std::vector<Vec2> out;
    out.reserve(r.size());
    for (std::size_t i = 0, n = r.size(); i < n; ++i) {
      const Vec2 prev = out.empty() ? r[(i + n - 1) % n] : out.back();
      const Vec2 p = r[i], next = r[(i + 1) % n];
      if (p == prev || p == next || orient2d(prev, p, next) == 0) {
        changed = true;
        continue;
      }
      out.push_back(p);
    }
    r = std::move(out);
  }
  if (r.size() < 3) throw InputError(what + ": a ring has fewer than 3 distinct corners (or zero area)");
  if (signed_area2(r) < 0) std::reverse(r.begin(), r.end());
  return r;
}

bool strictly_convex(const std::vector<Vec2>& r) {
  for (std::size_t i = 0, n = r.size(); i < n; ++i)
    if (orient2d(r[(i + n - 1) % n], r[i], r[(i + 1) % n]) <= 0) return false;
  // A strictly convex turn at every corner can still wind twice around (a star);
  // a convex ring turns once: every corner sees every other to its left.
  for (std::size_t i = 0, n = r.size(); i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      if (j != i && j != (i + 1) % n && orient2d(r[i], r[(i + 1) % n], r[j]) <= 0) return false;
  return true;
}

// Whether p lies inside or on triangle abc (CCW).
bool in_triangle(Vec2 a, Vec2 b, Vec2 c, Vec2 p) {
  return orient2d(a, b, p) >= 0 && orient2d(b, c, p) >= 0 && orient2d(c, a, p) >= 0;
}

// Ear clipping of a simple CCW ring without straight angles: n - 2 CCW triangles of ring
// indices. O(n^2) ear tests against the reflex vertices.
std::vector<std::array<int, 3>> ear_clip(const std::vector<Vec2>& r, const std::string& what) {
  const int n = static_cast<int>(r.size());
  std::vector<int> prev(n), next(n);
  for (int i = 0; i < n; ++i) {
    prev[i] = (i + n - 1) % n;
    next[i] = (i + 1) % n;
  }
  std::vector<char> reflex(n);
  const auto update = [&](int i) { reflex[i] = orient2d(r[prev[i]], r[i], r[next[i]]) <= 0; };
  for (int i = 0; i < n; ++i) update(i);
  std::vector<int> reflex_list;
  const auto is_ear = [&](int i) {
    if (reflex[i]) return false;
    const int a = prev[i], c = next[i];
    // Any remaining vertex inside or on the ear (other than its corners, or a copy of
    // one) blocks it; only reflex vertices can be inside a convex corner's ear.
    for (int j = next[c]; j != a; j = next[j]) {
      if (!reflex[j]) continue;
      if (r[j] == r[a] || r[j] == r[i] || r[j] == r[c]) continue;
      if (in_triangle(r[a], r[i], r[c], r[j])) return false;
    }
    return true;
  };
  std::vector<std::array<int, 3>> tris;
  tris.reserve(n - 2);
  int left = n, i = 0, misses = 0;
  while (left > 3) {
    if (is_ear(i)) {
      tris.push_back({prev[i], i, next[i]});
      const int a = prev[i], c = next[i];
      next[a] = c;
      prev[c] = a;
      --left;
      update(a);
      update(c);
      i = a;
      misses = 0;
    } else {
      i = next[i];
      if (++misses > left) throw InputError(what + ": cannot triangulate a ring (is it a simple polygon?)");
    }
  }
  if (orient2d(r[prev[i]], r[i], r[next[i]]) > 0) tris.push_back({prev[i], i, next[i]});
  return tris;
}

// Hertel-Mehlhorn: merge ear triangles across their diagonals while both ends of the
// diagonal stay strictly convex. Returns pieces as CCW lists of ring indices.
std::vector<std::vector<int>> convex_pieces(const std::vector<Vec2>& r, const std::string& what) {
  const auto tris = ear_clip(r, what);
  std::vector<std::vector<int>> pieces;
  for (const auto& t : tris) pieces.push_back({t[0], t[1], t[2]});
  std::vector<int> alias(pieces.size());
  std::iota(alias.begin(), alias.end(), 0);
  const auto find = [&](int p) {
    while (alias[p] != p) p = alias[p] = alias[alias[p]];
    return p;
  };
  // Diagonals (edges shared by two triangles), in triangle order: deterministic.
  const int n = static_cast<int>(r.size());
  std::map<std::pair<int, int>, std::vector<int>> edge_tris;
  for (std::size_t t = 0; t < tris.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = tris[t][k], b = tris[t][(k + 1) % 3];
      if ((a + 1) % n == b || (b + 1) % n == a) continue;  // a ring edge
      edge_tris[{std::min(a, b), std::max(a, b)}].push_back(static_cast<int>(t));
    }
  for (const auto& [edge, ts] : edge_tris) {
    if (ts.size() != 2) continue;
    const int p = find(ts[0]), q = find(ts[1]);
    if (p == q) continue;
    std::vector<int>&P = pieces[p], &Q = pieces[q];
    // Find u -> v in P and v -> u in Q.
    const auto pos = [](const std::vector<int>& poly, int v) {
      return static_cast<int>(std::find(poly.begin(), poly.end(), v) - poly.begin());
    };
    int u = edge.first, v = edge.second;
    const int np = static_cast<int>(P.size()), nq = static_cast<int>(Q.size());
    if (P[(pos(P, u) + 1) % np] != v) std::swap(u, v);
    const int pu = pos(P, u), pv = pos(P, v), qu = pos(Q, u), qv = pos(Q, v);
    if (P[(pu + 1) % np] != v || Q[(qv + 1) % nq] != u) continue;  // not a shared diagonal
    const int prev_p_u = P[(pu + np - 1) % np], next_p_v = P[(pv + 1) % np];
    const int prev_q_v = Q[(qv + nq - 1) % nq], next_q_u = Q[(qu + 1) % nq];
    if (orient2d(r[prev_p_u], r[u], r[next_q_u]) <= 0 || orient2d(r[prev_q_v], r[v], r[next_p_v]) <= 0)
      continue;
    std::vector<int> merged;
    merged.reserve(np + nq - 2);
    for (int k = pv;; k = (k + 1) % np) {  // v ... u along P
      merged.push_back(P[k]);
      if (k == pu) break;
    }
    for (int k = (qu + 1) % nq; k != qv; k = (k + 1) % nq)
      merged.push_back(Q[k]);  // after u .. before v along Q
    P = std::move(merged);
    Q.clear();
    alias[q] = p;
  }
  std::vector<std::vector<int>> out;
  for (auto& p : pieces)
    if (!p.empty()) out.push_back(std::move(p));
  return out;
}

std::unique_ptr<OGRPolygon> to_ogr(const std::vector<Vec2>& ring) {
  auto lr = std::make_unique<OGRLinearRing>();
  for (const Vec2& p : ring) lr->addPoint(p.x, p.y);
  lr->addPoint(ring.front().x, ring.front().y);
  auto poly = std::make_unique<OGRPolygon>();
  poly->addRingDirectly(lr.release());
  return poly;
}

void register_gdal() {
  static std::once_flag once;
  std::call_once(once, [] { GDALAllRegister(); });
}

}  // namespace

Aoi Aoi::box(const Box2& b) {
  if (!std::isfinite(b.min_x) || !std::isfinite(b.min_y) || !std::isfinite(b.max_x) ||
      !std::isfinite(b.max_y) || !(b.min_x < b.max_x) || !(b.min_y < b.max_y))
    throw ConfigError("--aoi: the box must have finite min < max in x and y");
  Aoi a;
  a.parts_ = {{{b.min_x, b.min_y}, {b.max_x, b.min_y}, {b.max_x, b.max_y}, {b.min_x, b.max_y}}};
  a.pieces_.push_back({a.parts_[0], b, {1, 1, 1, 1}});
  a.bounds_ = b;
  a.is_box_ = true;
  a.build_index();
  return a;
}

Aoi Aoi::polygon(std::vector<std::vector<Vec2>> parts, const std::string& what) {
  if (parts.empty()) throw InputError(what + ": no polygon");
  Aoi a;
  for (auto& ring : parts) a.parts_.push_back(clean_ring(std::move(ring), what));
  // Validity (simple rings, parts disjoint) through GEOS: the decomposition assumes it.
  {
    OGRMultiPolygon mp;
    for (const auto& ring : a.parts_) mp.addGeometryDirectly(to_ogr(ring).release());
    CPLPushErrorHandler(CPLQuietErrorHandler);
    const bool valid = a.parts_.size() == 1 ? mp.getGeometryRef(0)->IsValid() : mp.IsValid();
    CPLPopErrorHandler();
    if (!valid) throw InputError(what + ": not a valid polygon (a ring intersects itself, or parts overlap)");
  }
  for (const auto& ring : a.parts_) {
    for (const Vec2& p : ring) a.bounds_.expand(p.x, p.y);
    if (strictly_convex(ring)) {
      AoiPiece piece{ring, {}, std::vector<std::uint8_t>(ring.size(), 1)};
      for (const Vec2& p : ring) piece.bounds.expand(p.x, p.y);
      a.pieces_.push_back(std::move(piece));
      continue;
    }
    for (const auto& idx : convex_pieces(ring, what)) {
      AoiPiece piece;
      const int n = static_cast<int>(ring.size());
      for (std::size_t k = 0; k < idx.size(); ++k) {
        const int i = idx[k], j = idx[(k + 1) % idx.size()];
        piece.ring.push_back(ring[i]);
        piece.bounds.expand(ring[i].x, ring[i].y);
        piece.outline.push_back((i + 1) % n == j);
      }
      a.pieces_.push_back(std::move(piece));
    }
  }
  a.is_box_ = a.parts_.size() == 1 && a.parts_[0].size() == 4 && [&] {
    const auto& r = a.parts_[0];
    for (int i = 0; i < 4; ++i) {
      const Vec2 p = r[i], q = r[(i + 1) % 4];
      if (p.x != q.x && p.y != q.y) return false;
    }
    return true;
  }();
  a.build_index();
  return a;
}

double Aoi::area() const {
  double s = 0;
  for (const auto& r : parts_) s += 0.5 * signed_area2(r);
  return s;
}

void Aoi::build_index() {
  const std::size_t n = pieces_.size();
  const int side = std::clamp(static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n)))), 1, 512);
  cols_ = rows_ = side;
  cell_w_ = bounds_.width() / cols_;
  cell_h_ = bounds_.height() / rows_;
  const auto cells_of = [&](const Box2& b, int& c0, int& c1, int& r0, int& r1) {
    const auto col = [&](double x) {
      return cell_w_ > 0
                 ? std::clamp(static_cast<int>(std::floor((x - bounds_.min_x) / cell_w_)), 0, cols_ - 1)
                 : 0;
    };
    const auto row = [&](double y) {
      return cell_h_ > 0
                 ? std::clamp(static_cast<int>(std::floor((y - bounds_.min_y) / cell_h_)), 0, rows_ - 1)
                 : 0;
    };
    c0 = col(b.min_x);
    c1 = col(b.max_x);
    r0 = row(b.min_y);
    r1 = row(b.max_y);
  };
  std::vector<std::uint32_t> count(static_cast<std::size_t>(cols_) * rows_ + 1, 0);
  for (const auto& p : pieces_) {
    int c0, c1, r0, r1;
    cells_of(p.bounds, c0, c1, r0, r1);
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) ++count[static_cast<std::size_t>(r) * cols_ + c + 1];
  }
  std::partial_sum(count.begin(), count.end(), count.begin());
  cell_start_ = count;
  cell_items_.assign(count.back(), 0);
  std::vector<std::uint32_t> fill(count.begin(), count.end() - 1);
  for (std::uint32_t i = 0; i < n; ++i) {
    int c0, c1, r0, r1;
    cells_of(pieces_[i].bounds, c0, c1, r0, r1);
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) cell_items_[fill[static_cast<std::size_t>(r) * cols_ + c]++] = i;
  }
}

void Aoi::pieces_meeting(const Box2& b, std::vector<std::uint32_t>& out) const {
  out.clear();
  if (pieces_.empty() || !b.intersects(bounds_)) return;
  if (pieces_.size() == 1) {
    if (b.intersects(pieces_[0].bounds)) out.push_back(0);
    return;
  }
  const auto col = [&](double x) {
    return cell_w_ > 0 ? std::clamp(static_cast<int>(std::floor((x - bounds_.min_x) / cell_w_)), 0, cols_ - 1)
                       : 0;
  };
  const auto row = [&](double y) {
    return cell_h_ > 0 ? std::clamp(static_cast<int>(std::floor((y - bounds_.min_y) / cell_h_)), 0, rows_ - 1)
                       : 0;
  };
  for (int r = row(b.min_y); r <= row(b.max_y); ++r)
    for (int c = col(b.min_x); c <= col(b.max_x); ++c) {
      const std::size_t cell = static_cast<std::size_t>(r) * cols_ + c;
      for (std::uint32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k)
        if (b.intersects(pieces_[cell_items_[k]].bounds)) out.push_back(cell_items_[k]);
    }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

bool Aoi::contains(Vec2 p) const {
  std::vector<std::uint32_t> cand;
  pieces_meeting(Box2{p.x, p.y, p.x, p.y}, cand);
  for (std::uint32_t i : cand) {
    const auto& r = pieces_[i].ring;
    bool in = true;
    for (std::size_t k = 0; k < r.size() && in; ++k) in = orient2d(r[k], r[(k + 1) % r.size()], p) >= 0;
    if (in) return true;
  }
  return false;
}

Aoi parse_aoi_box(const std::string& text) {
  std::vector<double> v;
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = text.find(',', at);
    const std::string item = text.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    char* end = nullptr;
    const double d = std::strtod(item.c_str(), &end);
    while (end && (*end == ' ' || *end == '\t')) ++end;
    if (item.find_first_not_of(" \t") == std::string::npos || !end || *end != '\0')
      throw ConfigError("--aoi: '" + text + "' is not minx,miny,maxx,maxy (4 numbers separated by commas)");
    v.push_back(d);
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  if (v.size() != 4)
    throw ConfigError("--aoi: '" + text + "' is not minx,miny,maxx,maxy (4 numbers separated by commas)");
  return Aoi::box(Box2{v[0], v[1], v[2], v[3]});
}

Aoi aoi_box_in_crs(const Box2& box, const std::string& box_crs, const std::string& target_crs_wkt) {
  const Aoi b = Aoi::box(box);  // its checks first
  const std::string wkt = resolve_crs(box_crs, "--aoi-crs");
  const Transform to_store(wkt, target_crs_wkt, "--aoi-crs");
  if (to_store.identity()) return b;
  // Straight in the box's CRS, curved in the store's: 64 points an edge follow the
  // curve within centimetres over a degree of longitude.
  constexpr int kSteps = 64;
  const std::array<Vec2, 4> corner{Vec2{box.min_x, box.min_y}, Vec2{box.max_x, box.min_y},
                                   Vec2{box.max_x, box.max_y}, Vec2{box.min_x, box.max_y}};
  std::vector<double> x, y;
  for (int e = 0; e < 4; ++e)
    for (int i = 0; i < kSteps; ++i) {
      const Vec2 a = corner[e], c = corner[(e + 1) % 4];
      const double t = static_cast<double>(i) / kSteps;
      x.push_back(a.x + (c.x - a.x) * t);
      y.push_back(a.y + (c.y - a.y) * t);
    }
  const std::string what = "--aoi " + std::to_string(box.min_x) + "," + std::to_string(box.min_y) + "," +
                           std::to_string(box.max_x) + "," + std::to_string(box.max_y) + " in " +
                           crs_name(wkt);
  to_store.apply(x, y, what);
  std::vector<Vec2> ring(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) ring[i] = {x[i], y[i]};
  return Aoi::polygon({std::move(ring)}, what);
}

Aoi read_aoi_file(const std::filesystem::path& file, const std::string& target_crs_wkt) {
  register_gdal();
  const std::string what = file.string();
  GDALDatasetUniquePtr ds(GDALDataset::Open(file.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY));
  if (!ds) throw InputError(what + ": cannot open as a vector file (" + CPLGetLastErrorMsg() + ")");
  OGRSpatialReference target;
  const bool has_target =
      !target_crs_wkt.empty() && target.importFromWkt(target_crs_wkt.c_str()) == OGRERR_NONE;
  target.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRGeometry> all;
  std::size_t polygons = 0;
  for (OGRLayer* layer : ds->GetLayers()) {
    std::unique_ptr<OGRCoordinateTransformation> ct;
    const OGRSpatialReference* srs = layer->GetSpatialRef();
    if (!srs) {
      spdlog::warn("{}: layer {} has no CRS; taken to be in the store's CRS", what, layer->GetName());
    } else if (has_target && !srs->IsSame(&target)) {
      OGRSpatialReference src(*srs);
      src.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
      ct.reset(OGRCreateCoordinateTransformation(&src, &target));
      if (!ct)
        throw InputError(what + ": layer " + layer->GetName() +
                         ": no transformation from its CRS to the store's");
    }
    layer->ResetReading();
    for (auto& f : *layer) {
      const OGRGeometry* g0 = f->GetGeometryRef();
      if (!g0) continue;
      std::unique_ptr<OGRGeometry> g(g0->hasCurveGeometry() ? g0->getLinearGeometry() : g0->clone());
      const auto type = wkbFlatten(g->getGeometryType());
      if (type != wkbPolygon && type != wkbMultiPolygon) continue;
      g->flattenTo2D();
      if (ct && g->transform(ct.get()) != OGRERR_NONE)
        throw InputError(what + ": feature " + std::to_string(f->GetFID()) + " of layer " + layer->GetName() +
                         ": cannot reproject it to the store's CRS");
      if (!g->IsValid())
        throw InputError(what + ": feature " + std::to_string(f->GetFID()) + " of layer " + layer->GetName() +
                         " is not a valid polygon");
      ++polygons;
      if (!all) {
        all = std::move(g);
      } else {
        std::unique_ptr<OGRGeometry> u(all->Union(g.get()));
        if (!u) throw InputError(what + ": cannot union its polygons (" + CPLGetLastErrorMsg() + ")");
        all = std::move(u);
      }
    }
  }
  if (!all || polygons == 0) throw InputError(what + ": no polygon in the file");
  std::vector<std::vector<Vec2>> parts;
  const auto add_polygon = [&](const OGRPolygon* p) {
    if (p->getNumInteriorRings() > 0)
      throw InputError(what + ": the AOI has holes (interior rings), which are not supported");
    const OGRLinearRing* r = p->getExteriorRing();
    if (!r) return;
    std::vector<Vec2> ring;
    for (int i = 0; i < r->getNumPoints(); ++i) ring.push_back({r->getX(i), r->getY(i)});
    parts.push_back(std::move(ring));
  };
  const auto type = wkbFlatten(all->getGeometryType());
  if (type == wkbPolygon) {
    add_polygon(all->toPolygon());
  } else if (type == wkbMultiPolygon) {
    for (const OGRPolygon* p : *all->toMultiPolygon()) add_polygon(p);
  } else if (type == wkbGeometryCollection) {
    for (const OGRGeometry* g : *all->toGeometryCollection())
      if (wkbFlatten(g->getGeometryType()) == wkbPolygon) add_polygon(g->toPolygon());
  }
  if (parts.empty()) throw InputError(what + ": no polygon area in the file");
  return Aoi::polygon(std::move(parts), what);
}

}  // namespace tnm
