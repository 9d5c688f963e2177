// Scattered terrain points from any OGR source (CSV, GeoPackage PointZ, ...), in
// file order, reprojected to the working CRS; or those of a working-CRS window
// (OGR spatial filter, then the exact filter), or one streaming pass for the outline.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>
#include <optional>
#include <span>
#include <utility>

#include "core/error.hpp"
#include "core/log.hpp"
#include "io/convex_hull.hpp"
#include "io/crs.hpp"
#include "io/csv_points.hpp"
#include "io/point_index.hpp"
#include "io/terrain_readers.hpp"

namespace tnm::io_detail {
namespace {

std::string field_list(OGRFeatureDefn& defn) {
  std::string s;
  for (int i = 0; i < defn.GetFieldCount(); ++i) {
    if (i) s += ", ";
    s += defn.GetFieldDefn(i)->GetNameRef();
  }
  return s.empty() ? "none" : s;
}

int z_field_index(OGRLayer& layer, const TerrainInput& in, const std::string& where) {
  if (in.z_field.empty()) return -1;
  OGRFeatureDefn& defn = *layer.GetLayerDefn();
  const int i = defn.GetFieldIndex(in.z_field.c_str());
  if (i < 0) {
    throw InputError(
        fmt::format("{}: z_field '{}' not found (fields: {})", where, in.z_field, field_list(defn)));
  }
  return i;
}

// A feature as walk_points meets it: its FID and its geometry's envelope (if any).
struct FeatureSeen {
  GIntBig fid = OGRNullFID;
  const OGRGeometry* geometry = nullptr;  // (GDAL's feature)
  bool parsed = false;                    // a parsed line: the point (x, y)
  double x = 0, y = 0;
};

// Visits the points of the layer's current reading (filters applied), in reading
// order: feature(seen) once per feature, then valid(x, y, z, fid) for each point with
// a finite x, y and height, or bad(fid, what, located, x, y) for one without (located:
// its x, y are finite, so it has a position). Throws InputError for a point without Z
// when no z_field is set, a geometry that is not a point, or a read error. A plain
// text file's lines (csv_points.hpp) are parsed directly up to the first that is not
// plain; GDAL's driver reads the rest.
template <class Feature, class Valid, class Bad>
void walk_points(OGRLayer& layer, const TerrainInput& in, int zf, const std::string& where,
                 const std::optional<PlainCsv>& plain, Feature&& feature, Valid&& valid, Bad&& bad) {
  std::uint64_t skip = 0;
  if (plain) {
    const PlainCsvRead r = read_plain_csv(*plain, [&](std::span<const CsvPoint> pts, std::uint64_t fid0) {
      for (std::size_t i = 0; i < pts.size(); ++i) {
        const GIntBig fid = static_cast<GIntBig>(fid0 + i);
        feature(FeatureSeen{fid, nullptr, true, pts[i].x, pts[i].y});
        valid(pts[i].x, pts[i].y, pts[i].z, fid);
      }
    });
    if (r.complete) return;
    skip = r.rows;
    spdlog::debug("{}: {} lines parsed directly, the rest through GDAL's driver (from feature {})", where,
                  r.rows, r.rows + 1);
  }
  // A text column (CSV) is parsed here: GetFieldAsDouble reads "" or "abc" as 0.
  const bool z_text = zf >= 0 && layer.GetLayerDefn()->GetFieldDefn(zf)->GetType() == OFTString;
  const auto add = [&](const OGRPoint& p, OGRFeature& f) {
    const double x = p.getX(), y = p.getY();
    const bool located = std::isfinite(x) && std::isfinite(y);
    double z;
    if (zf >= 0) {
      if (!f.IsFieldSetAndNotNull(zf))
        return bad(f.GetFID(), fmt::format("z_field '{}' is null", in.z_field), located, x, y);
      if (z_text) {
        const char* text = f.GetFieldAsString(zf);
        while (*text == ' ' || *text == '\t') ++text;
        if (*text == '\0')
          return bad(f.GetFID(), fmt::format("z_field '{}' is null (empty)", in.z_field), located, x, y);
        char* end = nullptr;
        z = std::strtod(text, &end);
        while (end && (*end == ' ' || *end == '\t')) ++end;
        if (end == text || (end && *end != '\0'))
          return bad(f.GetFID(), fmt::format("z_field '{}' is not a number ('{}')", in.z_field, text), located, x, y);
      } else {
        z = f.GetFieldAsDouble(zf);
      }
    } else {
      if (!p.Is3D()) {
        throw InputError(fmt::format(
            "{} fid {}: the point has no Z (set terrain[i].z_field to read heights from an attribute)", where,
            f.GetFID()));
      }
      z = p.getZ();
    }
    if (!located) return bad(f.GetFID(), std::string("invalid x,y"), false, x, y);
    if (!std::isfinite(z)) return bad(f.GetFID(), fmt::format("invalid height {}", z), true, x, y);
    valid(x, y, z, f.GetFID());
  };
  GdalErrorCapture errors;
  layer.ResetReading();
  if (skip > 0 && layer.SetNextByIndex(static_cast<GIntBig>(skip)) != OGRERR_NONE)
    throw InputError(fmt::format("{}: read error at feature {}{}", where, skip + 1, errors.suffix()));
  for (std::unique_ptr<OGRFeature> f(layer.GetNextFeature()); f; f.reset(layer.GetNextFeature())) {
    feature(FeatureSeen{f->GetFID(), f->GetGeometryRef()});
    const OGRGeometry* g = f->GetGeometryRef();
    if (g == nullptr || g->IsEmpty()) {
      bad(f->GetFID(), std::string("no geometry"), false, 0.0, 0.0);
      continue;
    }
    switch (wkbFlatten(g->getGeometryType())) {
      case wkbPoint:
        add(*g->toPoint(), *f);
        break;
      case wkbMultiPoint:
        for (const OGRPoint* p : *g->toMultiPoint()) add(*p, *f);
        break;
      default:
        throw InputError(fmt::format("{} fid {}: geometry type {} is not a point", where, f->GetFID(),
                                     geometry_type_name(g->getGeometryType())));
    }
  }
  if (CPLGetLastErrorType() == CE_Failure) {
    throw InputError(fmt::format("{}: read error{}", where, errors.suffix()));
  }
}

// Points with a position but a bad height, gathered for one transform per chunk.
struct BadPoints {
  std::vector<double> x, y;
  std::vector<GIntBig> fid;
  std::vector<std::uint64_t> seq;
  std::vector<std::string> what;
  std::vector<char> ok;
  std::size_t add(double px, double py, GIntBig f, std::uint64_t s, const std::string& w) {
    x.push_back(px);
    y.push_back(py);
    fid.push_back(f);
    seq.push_back(s);
    what.push_back(w);
    return x.size();
  }
  // Transforms them (Transform::try_apply), calls each(i) for those that succeed (the
  // others are in no window), and empties the chunk.
  template <class Each>
  void flush(const Transform& tr, Each&& each) {
    ok.resize(x.size());
    tr.try_apply(x, y, ok);
    for (std::size_t i = 0; i < x.size(); ++i)
      if (ok[i]) each(i);
    x.clear();
    y.clear();
    fid.clear();
    seq.clear();
    what.clear();
  }
};

// OGRLayer::GetFeatureCount and GetExtent (the envelope of the non-empty geometries)
// of an unfiltered layer, added up over a pass that reads it anyway.
struct LayerTally {
  std::uint64_t features = 0;
  OGREnvelope env;
  bool any = false;
  void add(const OGRFeature& f) { add(f.GetGeometryRef()); }
  void add(const OGRGeometry* g) {
    ++features;
    if (g == nullptr || g->IsEmpty()) return;
    OGREnvelope e;
    g->getEnvelope(&e);
    merge(e);
  }
  void add(const FeatureSeen& f) {
    if (!f.parsed) return add(f.geometry);
    ++features;
    OGREnvelope e;
    e.MinX = e.MaxX = f.x;
    e.MinY = e.MaxY = f.y;
    merge(e);
  }
  void merge(const OGREnvelope& e) {
    if (any) {
      env.Merge(e);
    } else {
      env = e;
      any = true;
    }
  }
  Box2 extent() const { return any ? Box2{env.MinX, env.MinY, env.MaxX, env.MaxY} : Box2{}; }
};

// Marks (in drop) every point whose x, y equals an earlier one's in the given order,
// keeping the first: drop[k] = 1 when its height is the same as the kept point's, 2
// when it differs (a conflict, see on_bad_sample), and head[k] = the kept point's k.
// Returns how many are dropped. Sorting indices keeps this O(n log n) and exact.
std::uint64_t mark_duplicates(std::span<const double> xs, std::span<const double> ys, std::span<const double> zs,
                              std::span<const std::uint32_t> order_in, std::vector<char>& drop,
                              std::vector<std::uint32_t>& head) {
  std::vector<std::uint32_t> rank(order_in.size());
  std::iota(rank.begin(), rank.end(), 0u);
  std::sort(rank.begin(), rank.end(), [&](std::uint32_t a, std::uint32_t b) {
    const std::uint32_t i = order_in[a], j = order_in[b];
    if (xs[i] != xs[j]) return xs[i] < xs[j];
    if (ys[i] != ys[j]) return ys[i] < ys[j];
    return a < b;
  });
  drop.assign(order_in.size(), 0);
  head.assign(order_in.size(), 0);
  std::uint64_t n = 0;
  std::uint32_t first = rank.empty() ? 0 : rank[0];  // the kept point of the current x,y
  for (std::size_t k = 1; k < rank.size(); ++k) {
    const std::uint32_t a = order_in[first], b = order_in[rank[k]];
    if (xs[a] == xs[b] && ys[a] == ys[b]) {
      drop[rank[k]] = zs[a] == zs[b] ? 1 : 2;  // `first` precedes it (ties sorted by rank)
      head[rank[k]] = first;
      ++n;
    } else {
      first = rank[k];
    }
  }
  return n;
}

// The first conflicting duplicate in the order (on_bad_sample: fail).
[[noreturn]] void fail_duplicate(const std::string& where, double x, double y, double z_kept, double z_dup,
                                 std::int64_t fid_kept, std::int64_t fid_dup) {
  throw InputError(fmt::format("{} fid {}: duplicate x,y ({}, {}) of fid {} with another height ({} and {}) "
                               "(on_bad_sample: fail)",
                               where, fid_dup, x, y, fid_kept, z_dup, z_kept));
}

// The window's points (indices `order` into xs, ys, zs, fids, in file order) into
// s.points, each x,y once: the first in file order is kept, and a later one with
// another height is a conflict (skipped, or fatal with fail).
void keep_first_of_duplicates(TerrainSamples& s, const std::string& where, bool fail,
                              std::span<const double> xs, std::span<const double> ys,
                              std::span<const double> zs, std::span<const GIntBig> fids,
                              std::span<const std::uint32_t> order) {
  std::vector<char> drop;
  std::vector<std::uint32_t> head;
  s.duplicates_skipped = mark_duplicates(xs, ys, zs, order, drop, head);
  s.points.reserve(order.size() - s.duplicates_skipped);
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::uint32_t i = order[k];
    if (drop[k] == 2) {
      const std::uint32_t h = order[head[k]];
      if (fail) fail_duplicate(where, xs[i], ys[i], zs[h], zs[i], fids[h], fids[i]);
      s.skipped.push_back({{xs[i], ys[i]}, SkippedSample::Fault::duplicate_conflict});
    }
    if (!drop[k]) s.points.push_back({xs[i], ys[i], zs[i]});
  }
}

// read_points_box through the layer's index: the same samples, counts and errors.
TerrainSamples read_indexed_box(const PointIndex& index, const Box2& box, const std::string& where, bool fail,
                                TerrainSamples s) {
  std::vector<double> xs, ys, zs;
  std::vector<GIntBig> fids;
  const IndexedPoint* first_bad = nullptr;
  const std::vector<IndexedPoint> got = index.in_box(box);  // in file order
  for (const IndexedPoint& p : got) {
    if (p.bad) {
      ++s.invalid_skipped;
      s.skipped.push_back({{p.x, p.y}, SkippedSample::Fault::invalid_height});
      if (!first_bad) first_bad = &p;
      continue;
    }
    xs.push_back(p.x);
    ys.push_back(p.y);
    zs.push_back(p.z);
    fids.push_back(p.fid);
  }
  if (fail && first_bad) {
    throw InputError(fmt::format("{} fid {}: {} (on_bad_sample: fail)", where, first_bad->fid,
                                 index.message(first_bad->bad)));
  }
  if (xs.size() >= kNone) throw InputError(fmt::format("{}: {} points are too many", where, xs.size()));
  std::vector<std::uint32_t> order(xs.size());
  std::iota(order.begin(), order.end(), 0u);
  keep_first_of_duplicates(s, where, fail, xs, ys, zs, fids, order);
  return s;
}

}  // namespace

TerrainInfo points_info(GDALDataset& ds, const TerrainInput& in, const std::string& path, std::uint64_t count,
                        const Box2& extent) {
  OGRLayer* layer = find_layer(ds, path, in.layer);
  const std::string where = fmt::format("{}:{}", path, layer->GetName());
  TerrainInfo info;
  info.path = path;
  info.crs_wkt = terrain_crs(layer->GetSpatialRef(), in, where, "layer");
  z_field_index(*layer, in, where);
  info.extent = extent;
  info.count = count;
  info.lonlat = lonlat_box(info.extent, info.crs_wkt, where);
  return info;
}

TerrainInfo inspect_points(GDALDataset& ds, const TerrainInput& in, const std::string& path) {
  OGRLayer* layer = find_layer(ds, path, in.layer);
  const std::string where = fmt::format("{}:{}", path, layer->GetName());
  terrain_crs(layer->GetSpatialRef(), in, where, "layer");  // its errors before a pass
  const int zf = z_field_index(*layer, in, where);
  GdalErrorCapture errors;
  if (layer->TestCapability(OLCFastGetExtent) || layer->TestCapability(OLCFastFeatureCount)) {
    OGREnvelope env;
    Box2 extent;
    if (layer->GetExtent(&env, TRUE) == OGRERR_NONE) extent = Box2{env.MinX, env.MinY, env.MaxX, env.MaxY};
    const GIntBig n = layer->GetFeatureCount(TRUE);
    return points_info(ds, in, path, n > 0 ? static_cast<std::uint64_t>(n) : 0, extent);
  }
  // Both would be a pass over the layer (a CSV is parsed again for each): one pass, a
  // plain text file's lines parsed directly.
  LayerTally tally;
  if (const auto plain = plain_csv(ds, *layer, zf, path)) {
    const auto none = [](auto&&...) {};
    walk_points(
        *layer, in, zf, where, plain, [&](const FeatureSeen& f) { tally.add(f); }, none, none);
    return points_info(ds, in, path, tally.features, tally.extent());
  }
  layer->ResetReading();
  for (const auto& f : *layer) tally.add(*f);
  if (CPLGetLastErrorType() == CE_Failure)
    throw InputError(fmt::format("{}: read error{}", where, errors.suffix()));
  return points_info(ds, in, path, tally.features, tally.extent());
}

TerrainSamples read_points(GDALDataset& ds, const TerrainInput& in, const std::string& path,
                           const std::string& working_wkt, const std::string& on_bad_sample) {
  OGRLayer* layer = find_layer(ds, path, in.layer);
  const std::string where = fmt::format("{}:{}", path, layer->GetName());
  const std::string crs = terrain_crs(layer->GetSpatialRef(), in, where, "layer");
  const int zf = z_field_index(*layer, in, where);
  const bool fail = on_bad_sample == "fail";
  const Transform tr(crs, working_wkt, where);

  TerrainSamples s;
  std::vector<double> xs, ys, zs;
  std::vector<GIntBig> fids;
  if (const GIntBig n = layer->GetFeatureCount(FALSE); n > 0) {
    xs.reserve(n);
    ys.reserve(n);
    zs.reserve(n);
    fids.reserve(n);
  }
  walk_points(
      *layer, in, zf, where, plain_csv(ds, *layer, zf, path), [](const FeatureSeen&) {},
      [&](double x, double y, double z, GIntBig fid) {
        xs.push_back(x);
        ys.push_back(y);
        zs.push_back(z);
        fids.push_back(fid);
      },
      [&](GIntBig fid, const std::string& what, bool, double, double) {
        if (fail) throw InputError(fmt::format("{} fid {}: {} (on_bad_sample: fail)", where, fid, what));
        ++s.invalid_skipped;
      });
  if (xs.empty()) throw InputError(fmt::format("{}: no valid sample (no point with a valid height)", where));
  if (xs.size() >= kNone) throw InputError(fmt::format("{}: {} points are too many", where, xs.size()));
  tr.apply(xs, ys, where);

  // Duplicate x,y (in the working CRS, where the triangulation needs them distinct):
  // keep the first in file order.
  std::vector<std::uint32_t> order(xs.size());
  std::iota(order.begin(), order.end(), 0u);
  std::vector<char> drop;
  std::vector<std::uint32_t> head;
  s.duplicates_skipped = mark_duplicates(xs, ys, zs, order, drop, head);
  s.points.reserve(xs.size() - s.duplicates_skipped);
  for (std::size_t i = 0; i < xs.size(); ++i) {
    if (drop[i] == 2 && fail) fail_duplicate(where, xs[i], ys[i], zs[head[i]], zs[i], fids[head[i]], fids[i]);
    if (!drop[i]) s.points.push_back({xs[i], ys[i], zs[i]});
  }

  s.domain = convex_hull(s.points);
  if (s.domain.size() < 3) {
    throw InputError(fmt::format("{}: the points span no area (fewer than 3 points not on one line)", where));
  }
  return s;
}

PointsSummary scan_points(GDALDataset& ds, const TerrainInput& in, const std::string& path,
                          const std::string& working_wkt) {
  OGRLayer* layer = find_layer(ds, path, in.layer);
  const std::string where = fmt::format("{}:{}", path, layer->GetName());
  const std::string crs = terrain_crs(layer->GetSpatialRef(), in, where, "layer");
  const int zf = z_field_index(*layer, in, where);
  const Transform tr(crs, working_wkt, where);

  // The hull of a union is the hull of the union of the parts' hulls, and
  // convex_hull's output (strict vertices, counterclockwise from the lowest x, y) is
  // unique, so a running hull over chunks equals read_points' hull of everything.
  constexpr std::size_t kChunk = 1 << 16;
  PointsSummary sum;
  // The same pass indexes the points (point_index.hpp). Without a fast spatial filter
  // every window read would parse the whole layer again (a CSV); with one (a
  // GeoPackage's R-tree) the index is still 4-5 times faster, and when its temporary
  // file cannot be written the windows use the filter instead.
  // TNM_TEST_NO_POINT_INDEX=1 makes them use it (the tests of that path).
  const bool fast = layer->TestCapability(OLCFastSpatialFilter);
  std::optional<PointIndex::Builder> index;
  const auto to_index = [&](auto&& f) {
    if (!index) return;
    try {
      f(*index);
    } catch (const RuntimeError& e) {
      if (!fast) throw;
      spdlog::debug("{} (its windows use the layer's spatial filter)", e.what());
      index.reset();
    }
  };
  const char* no_index = std::getenv("TNM_TEST_NO_POINT_INDEX");
  if (!(fast && no_index && std::string(no_index) == "1")) {
    try {
      index.emplace();
    } catch (const RuntimeError& e) {
      if (!fast) throw;
      spdlog::debug("{} (its windows use the layer's spatial filter)", e.what());
    }
  }
  std::vector<double> xs, ys, zs;
  std::vector<GIntBig> fids;
  std::vector<std::uint64_t> seqs;
  std::vector<Vec2> xy;
  RunningHull hull;
  std::uint64_t valid = 0, seq = 0;
  const auto flush = [&] {
    if (xs.empty()) return;
    tr.apply(xs, ys, where);
    xy.clear();
    for (std::size_t i = 0; i < xs.size(); ++i) xy.push_back({xs[i], ys[i]});
    hull.add(xy);
    to_index([&](PointIndex::Builder& b) {
      for (std::size_t i = 0; i < xs.size(); ++i) b.add(xs[i], ys[i], zs[i], fids[i], seqs[i]);
    });
    xs.clear();
    ys.clear();
    zs.clear();
    fids.clear();
    seqs.clear();
  };
  // Bad heights with a position, for the index (read_points_box counts them).
  BadPoints bad;
  const auto flush_bad = [&] {
    to_index([&](PointIndex::Builder& b) {
      bad.flush(tr,
                [&](std::size_t i) { b.add_bad(bad.x[i], bad.y[i], bad.fid[i], bad.seq[i], bad.what[i]); });
    });
  };
  LayerTally tally;
  GIntBig last_fid = 0;
  bool first = true;
  walk_points(
      *layer, in, zf, where, plain_csv(ds, *layer, zf, path),
      [&](const FeatureSeen& f) {
        tally.add(f);
        const GIntBig fid = f.fid;
        if (fid == OGRNullFID || (!first && fid <= last_fid)) sum.fid_order = false;
        last_fid = fid;
        first = false;
      },
      [&](double x, double y, double z, GIntBig fid) {
        ++valid;
        xs.push_back(x);
        ys.push_back(y);
        if (index) {
          zs.push_back(z);
          fids.push_back(fid);
          seqs.push_back(seq++);
        }
        if (xs.size() == kChunk) flush();
      },
      [&](GIntBig fid, const std::string& what, bool located, double x, double y) {
        if (located) {
          if (!index) return;
          if (bad.add(x, y, fid, seq++, what) == kChunk) flush_bad();
          return;
        }
        if (sum.unlocated_bad++ == 0)
          sum.first_unlocated_bad = fmt::format("{} fid {}: {}", where, fid, what);
      });
  flush();
  if (index) flush_bad();
  to_index([&](PointIndex::Builder& b) { sum.index = b.finish(); });
  sum.hull = hull.hull();
  sum.features = tally.features;
  sum.layer_extent = tally.extent();
  sum.where = where;
  if (valid == 0) throw InputError(fmt::format("{}: no valid sample (no point with a valid height)", where));
  if (sum.hull.size() < 3) {
    throw InputError(fmt::format("{}: the points span no area (fewer than 3 points not on one line)", where));
  }
  return sum;
}

TerrainSamples read_indexed_points_box(const PointsSummary& summary, const std::string& on_bad_sample,
                                       const Box2& box) {
  const bool fail = on_bad_sample == "fail";
  if (fail && summary.unlocated_bad > 0) {
    // Such a feature belongs to no window; read_terrain would fail on it.
    throw InputError(fmt::format("{} (on_bad_sample: fail)", summary.first_unlocated_bad));
  }
  TerrainSamples s;
  s.unlocated_skipped = summary.unlocated_bad;
  if (box.empty()) return s;
  return read_indexed_box(*summary.index, box, summary.where, fail, std::move(s));
}

TerrainSamples read_points_box(GDALDataset& ds, const TerrainInput& in, const std::string& path,
                               const std::string& working_wkt, const std::string& on_bad_sample,
                               const Box2& box, const PointsSummary& summary) {
  if (summary.index) return read_indexed_points_box(summary, on_bad_sample, box);
  OGRLayer* layer = find_layer(ds, path, in.layer);
  const std::string where = fmt::format("{}:{}", path, layer->GetName());
  const std::string crs = terrain_crs(layer->GetSpatialRef(), in, where, "layer");
  const int zf = z_field_index(*layer, in, where);
  const bool fail = on_bad_sample == "fail";
  const Transform tr(crs, working_wkt, where);
  if (fail && summary.unlocated_bad > 0) {
    // Such a feature belongs to no window; read_terrain would fail on it.
    throw InputError(fmt::format("{} (on_bad_sample: fail)", summary.first_unlocated_bad));
  }
  TerrainSamples s;
  s.unlocated_skipped = summary.unlocated_bad;
  if (box.empty()) return s;

  // The spatial filter may return features in another order (an R-tree join): when
  // the file order is by fid, sorting on fid restores it; otherwise read everything.
  std::optional<Box2> filter;
  if (summary.fid_order) filter = map_window(box, working_wkt, crs, where);
  struct FilterReset {
    OGRLayer* layer;
    ~FilterReset() { layer->SetSpatialFilter(nullptr); }
  } reset{layer};
  if (filter) layer->SetSpatialFilterRect(filter->min_x, filter->min_y, filter->max_x, filter->max_y);

  // Streamed in chunks, keeping only what lies in the box, so that memory follows the
  // window even when the whole layer has to be read.
  constexpr std::size_t kChunk = 1 << 16;
  std::vector<double> xs, ys, zs;  // kept: in the box, working CRS
  std::vector<GIntBig> fids;
  std::vector<double> cx, cy, cz;  // the chunk being read
  std::vector<GIntBig> cf;
  const auto flush = [&] {
    tr.apply(cx, cy, where);
    for (std::size_t i = 0; i < cx.size(); ++i) {
      if (!box.contains(cx[i], cy[i])) continue;
      xs.push_back(cx[i]);
      ys.push_back(cy[i]);
      zs.push_back(cz[i]);
      fids.push_back(cf[i]);
    }
    cx.clear();
    cy.clear();
    cz.clear();
    cf.clear();
  };
  // Bad heights positioned in the box: counted, or the first in file order fails.
  BadPoints bad;
  std::optional<std::pair<GIntBig, std::string>> first_bad;
  std::vector<std::pair<GIntBig, Vec2>> bad_at;  // skipped, positioned in the box
  const auto flush_bad = [&] {
    bad.flush(tr, [&](std::size_t i) {
      if (!box.contains(bad.x[i], bad.y[i])) return;
      ++s.invalid_skipped;
      bad_at.emplace_back(bad.fid[i], Vec2{bad.x[i], bad.y[i]});
      if (!first_bad || (filter && bad.fid[i] < first_bad->first)) first_bad.emplace(bad.fid[i], bad.what[i]);
    });
  };
  walk_points(
      *layer, in, zf, where, plain_csv(ds, *layer, zf, path), [](const FeatureSeen&) {},
      [&](double x, double y, double z, GIntBig fid) {
        cx.push_back(x);
        cy.push_back(y);
        cz.push_back(z);
        cf.push_back(fid);
        if (cx.size() == kChunk) flush();
      },
      [&](GIntBig fid, const std::string& what, bool located, double x, double y) {
        if (!located) return;  // no position: in no window (see summary.unlocated_bad)
        if (bad.add(x, y, fid, 0, what) == kChunk) flush_bad();
      });
  flush();
  flush_bad();
  // In file order, as read_terrain meets them (a filtered read comes in another order).
  if (filter) std::stable_sort(bad_at.begin(), bad_at.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [fid, at] : bad_at) s.skipped.push_back({at, SkippedSample::Fault::invalid_height});
  if (fail && first_bad) {
    throw InputError(
        fmt::format("{} fid {}: {} (on_bad_sample: fail)", where, first_bad->first, first_bad->second));
  }
  if (xs.size() >= kNone) throw InputError(fmt::format("{}: {} points are too many", where, xs.size()));

  std::vector<std::uint32_t> order(xs.size());
  std::iota(order.begin(), order.end(), 0u);
  // Stable: the points of one multipoint feature keep their order.
  if (filter) std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return fids[a] < fids[b]; });
  keep_first_of_duplicates(s, where, fail, xs, ys, zs, fids, order);
  return s;
}

}  // namespace tnm::io_detail
