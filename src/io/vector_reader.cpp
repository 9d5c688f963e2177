// Network layers: OGR features -> parts in the working CRS, checked (zero length,
// self-intersection, unclosed lakes, z) and clipped to the terrain domain.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "core/error.hpp"
#include "core/log.hpp"
#include "io/crs.hpp"
#include "io/domain_clipper.hpp"
#include "io/gdal_support.hpp"
#include "io/readers.hpp"
#include "io/self_intersection.hpp"

namespace tnm {
namespace {

using io_detail::DomainClipper;
using io_detail::GdalErrorCapture;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct RawPart {
  enum class Kind { line, closed_line, ring };
  std::vector<Vec3> pts;  // as stored (a ring keeps its closing point here)
  Kind kind = Kind::line;
  int polygon = -1;  // rings: index of their polygon within the feature
};

Field::Type field_type(OGRFieldType t) {
  switch (t) {
    case OFTInteger:
    case OFTInteger64:
      return Field::Type::integer;
    case OFTReal:
      return Field::Type::real;
    default:
      return Field::Type::string;
  }
}

std::string field_value(OGRFeature& f, int i, Field::Type type) {
  if (!f.IsFieldSetAndNotNull(i)) return "";
  switch (type) {
    case Field::Type::integer:
      return std::to_string(f.GetFieldAsInteger64(i));
    case Field::Type::real:
      return fmt::format("{}", f.GetFieldAsDouble(i));  // shortest round-trip
    default:
      return f.GetFieldAsString(i);
  }
}

std::vector<Vec3> curve_points(const OGRSimpleCurve& c, double z_const, bool z_from_geometry) {
  std::vector<Vec3> pts(static_cast<std::size_t>(c.getNumPoints()));
  for (int i = 0; i < c.getNumPoints(); ++i)
    pts[i] = {c.getX(i), c.getY(i), z_from_geometry ? c.getZ(i) : z_const};
  return pts;
}

bool same_xy(const Vec3& a, const Vec3& b) { return a.x == b.x && a.y == b.y; }

// Drops consecutive points with equal x,y (keeping the first); for a closed chain
// also the closing point and any point equal to the first at the end.
void dedupe(std::vector<Vec3>& pts, bool closed) {
  auto end = std::unique(pts.begin(), pts.end(), same_xy);
  pts.erase(end, pts.end());
  if (closed)
    while (pts.size() > 1 && same_xy(pts.front(), pts.back())) pts.pop_back();
}

// z of a vertex produced by polygon clipping: the original vertex's z where it is
// one, else interpolated along the original edge it lies on, else the polygon's
// common z (NaN if its vertices differ: left to terrain sampling).
class ZRestorer {
 public:
  ZRestorer(std::vector<std::vector<Vec3>> rings, double tol) : rings_(std::move(rings)), tol_(tol) {
    for (const auto& r : rings_)
      for (const Vec3& p : r) sorted_.push_back(p);
    std::sort(sorted_.begin(), sorted_.end(), less);
    common_ = sorted_.empty() ? kNaN : sorted_.front().z;
    for (const Vec3& p : sorted_)
      if (!(p.z == common_ || (std::isnan(p.z) && std::isnan(common_)))) common_ = kNaN;
  }
  double z(double x, double y) const {
    const Vec3 key{x, y, -std::numeric_limits<double>::infinity()};
    auto it = std::lower_bound(sorted_.begin(), sorted_.end(), key, less);
    if (it != sorted_.end() && it->x == x && it->y == y) return it->z;
    double best = tol_ * tol_;
    double z = common_;
    for (const auto& r : rings_) {
      for (std::size_t i = 0, n = r.size(); i < n; ++i) {
        const Vec3 &a = r[i], &b = r[(i + 1) % n];
        const double d2 = distance2_point_segment({x, y}, a.xy(), b.xy());
        if (d2 <= best) {
          best = d2;
          const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
          const double t = l2 > 0 ? std::clamp(((x - a.x) * dx + (y - a.y) * dy) / l2, 0.0, 1.0) : 0.0;
          z = a.z + t * (b.z - a.z);
        }
      }
    }
    return z;
  }

 private:
  static bool less(const Vec3& a, const Vec3& b) {
    if (a.x != b.x) return a.x < b.x;
    if (a.y != b.y) return a.y < b.y;
    return a.z < b.z;
  }
  std::vector<std::vector<Vec3>> rings_;
  std::vector<Vec3> sorted_;
  double tol_;
  double common_;
};

void collect_rings(const OGRGeometry* g, std::vector<std::vector<Vec3>>& out) {
  switch (wkbFlatten(g->getGeometryType())) {
    case wkbPolygon:
      for (const OGRLinearRing* r : *g->toPolygon()) {
        std::vector<Vec3> pts(static_cast<std::size_t>(r->getNumPoints()));
        for (int i = 0; i < r->getNumPoints(); ++i) pts[i] = {r->getX(i), r->getY(i), 0};
        out.push_back(std::move(pts));
      }
      break;
    case wkbMultiPolygon:
    case wkbGeometryCollection:
      for (const OGRGeometry* h : *g->toGeometryCollection()) collect_rings(h, out);
      break;
    default:
      break;  // points or lines where the polygon only touches the outline
  }
}

class NetworkReader {
 public:
  NetworkReader(const NetworkInput& in, std::string path, std::string layer, const std::vector<Vec2>& domain,
                const std::string& on_bad_feature, std::vector<std::string>* warnings)
      : in_(in),
        path_(std::move(path)),
        layer_(std::move(layer)),
        clipper_(domain),
        skip_(on_bad_feature == "skip"),
        warnings_(warnings) {
    OGRLinearRing* ring = new OGRLinearRing;
    for (Vec2 p : domain) ring->addPoint(p.x, p.y);
    ring->addPoint(domain.front().x, domain.front().y);
    domain_poly_.addRingDirectly(ring);
  }

  std::string where(std::int64_t fid) const { return fmt::format("{}:{} fid {}", path_, layer_, fid); }

  // A bad part: throws with on_bad_feature: fail, else records a warning and the
  // skipped item. `at` is in the layer's CRS when source_crs, else in the working CRS.
  void bad(std::int64_t fid, const std::string& what, std::optional<Vec2> at = std::nullopt,
           bool source_crs = false) {
    if (!skip_) throw InputError(fmt::format("{}: {}", where(fid), what));
    const std::string w = fmt::format("{}: {} (skipped: on_bad_feature: skip)", where(fid), what);
    spdlog::debug("{}", w);
    if (warnings_) warnings_->push_back(w);
    SkippedFeature sf;
    sf.fid = fid;
    sf.reason = what;
    if (at && source_crs && tr_) {
      try {
        at = tr_->apply(*at, where(fid));
      } catch (const Error&) {
        at.reset();
      }
    }
    if (at && std::isfinite(at->x) && std::isfinite(at->y)) {
      sf.x = at->x;
      sf.y = at->y;
    }
    skipped.push_back(std::move(sf));
  }

  std::vector<SkippedFeature> skipped;

  // Geometry -> raw parts in the source CRS. Returns false for a type that does not fit.
  void collect(const OGRGeometry* g, std::int64_t fid, double z_const, bool z_geom,
               std::vector<RawPart>& parts, int& polygons) {
    const bool lake = in_.cls == NetworkClass::lake;
    switch (wkbFlatten(g->getGeometryType())) {
      case wkbLineString: {
        RawPart p;
        p.pts = curve_points(*g->toLineString(), z_const, z_geom);
        const bool closed = p.pts.size() >= 3 && same_xy(p.pts.front(), p.pts.back());
        if (lake) {
          if (!closed) {
            if (p.pts.empty()) return;
            bad(fid,
                fmt::format("unclosed lake: the line starts at ({}, {}) but ends at ({}, {})", p.pts.front().x,
                            p.pts.front().y, p.pts.back().x, p.pts.back().y),
                p.pts.back().xy(), true);
            return;
          }
          p.kind = RawPart::Kind::ring;
          p.polygon = polygons++;
        } else if (closed) {
          p.kind = RawPart::Kind::closed_line;
        }
        parts.push_back(std::move(p));
        return;
      }
      case wkbPolygon: {
        const int id = polygons++;
        for (const OGRLinearRing* r : *g->toPolygon()) {
          RawPart p;
          p.pts = curve_points(*r, z_const, z_geom);
          p.kind = RawPart::Kind::ring;
          p.polygon = id;
          parts.push_back(std::move(p));
        }
        return;
      }
      case wkbMultiLineString:
      case wkbMultiPolygon:
      case wkbGeometryCollection:
        for (const OGRGeometry* h : *g->toGeometryCollection())
          collect(h, fid, z_const, z_geom, parts, polygons);
        return;
      default:
        throw InputError(
            fmt::format("{}: geometry type {} does not fit class {}{}", where(fid),
                        io_detail::geometry_type_name(g->getGeometryType()), to_string(in_.cls),
                        lake ? " (a lake needs polygons or closed lines)" : " (expected lines or polygons)"));
    }
  }

  // Checks one cleaned part; returns false (after bad()) if it is to be dropped.
  bool check(std::int64_t fid, const std::vector<Vec3>& pts, bool closed) {
    if (pts.size() < 2) {
      bad(fid, "zero-length link", pts.empty() ? std::nullopt : std::optional<Vec2>(pts.front().xy()));
      return false;
    }
    if (const auto p = io_detail::find_self_intersection(pts, closed)) {
      bad(fid, fmt::format("self-intersecting link at ({}, {})", p->x, p->y), Vec2{p->x, p->y});
      return false;
    }
    return true;
  }

  void add_line_pieces(const std::vector<Vec3>& pts, Feature& f) {
    for (auto& piece : clipper_.clip(pts))
      f.parts.push_back({std::move(piece.points), false, piece.clipped_start, piece.clipped_end});
  }

  void add_closed_line(const std::vector<Vec3>& pts, Feature& f) {
    std::vector<Vec3> loop = pts;
    loop.push_back(pts.front());
    auto pieces = clipper_.clip(loop);
    if (pieces.size() == 1 && pieces[0].whole) {
      f.parts.push_back({pts, true, false, false});
      return;
    }
    // The piece through the loop's start vertex comes out as a last and a first piece.
    if (pieces.size() >= 2 && !pieces.front().clipped_start && !pieces.back().clipped_end) {
      auto& last = pieces.back();
      last.points.insert(last.points.end(), pieces.front().points.begin() + 1, pieces.front().points.end());
      last.clipped_end = pieces.front().clipped_end;
      pieces.erase(pieces.begin());
    }
    for (auto& piece : pieces)
      f.parts.push_back({std::move(piece.points), false, piece.clipped_start, piece.clipped_end});
  }

  void add_polygon(std::int64_t fid, std::vector<std::vector<Vec3>> rings, Feature& f) {
    bool all_whole = true;
    Box2 pb;
    for (const auto& r : rings) {
      for (const Vec3& p : r) pb.expand(p.x, p.y);
      std::vector<Vec3> loop = r;
      loop.push_back(r.front());
      const auto pieces = clipper_.clip(loop);
      if (!(pieces.size() == 1 && pieces[0].whole)) all_whole = false;
    }
    if (all_whole) {
      for (auto& r : rings) f.parts.push_back({std::move(r), true, false, false});
      return;
    }
    if (!pb.intersects(clipper_.box())) return;
    // Cut by the outline: clip the polygon (not its rings as lines) so that each piece
    // of the lake stays a closed ring, part of it along the outline.
    OGRPolygon poly;
    for (const auto& r : rings) {
      auto* lr = new OGRLinearRing;
      for (const Vec3& p : r) lr->addPoint(p.x, p.y);
      lr->addPoint(r.front().x, r.front().y);
      poly.addRingDirectly(lr);
    }
    GdalErrorCapture errors;
    std::unique_ptr<OGRGeometry> clipped(poly.Intersection(&domain_poly_));
    if (!clipped) {
      bad(fid,
          fmt::format("cannot clip the polygon to the terrain domain (invalid polygon?){}", errors.suffix()),
          rings.front().front().xy());
      return;
    }
    std::vector<std::vector<Vec3>> out;
    collect_rings(clipped.get(), out);
    const ZRestorer zr(std::move(rings), clipper_.tolerance());
    for (auto& r : out) {
      dedupe(r, true);
      if (r.size() < 3) continue;
      for (Vec3& p : r) p.z = zr.z(p.x, p.y);
      f.parts.push_back({std::move(r), true, false, false});
    }
  }

  void process(OGRFeature& of, const Transform& tr, int z_index, std::vector<Field> const& fields,
               std::vector<Feature>& out) {
    Feature f;
    f.fid = of.GetFID();
    f.values.reserve(fields.size());
    for (std::size_t i = 0; i < fields.size(); ++i)
      f.values.push_back(field_value(of, static_cast<int>(i), fields[i].type));
    const OGRGeometry* g = of.GetGeometryRef();
    if (g == nullptr || g->IsEmpty()) return;  // reported by scan_geometryless()
    std::unique_ptr<OGRGeometry> linear;
    if (g->hasCurveGeometry()) {
      linear.reset(g->getLinearGeometry());
      g = linear.get();
    }
    double z_const = kNaN;
    const bool z_geom = in_.z == ZSource::geometry;
    if (z_geom && !wkbHasZ(g->getGeometryType())) {
      throw InputError(fmt::format("{}: z: geometry but the geometry has no Z", where(f.fid)));
    }
    if (in_.z == ZSource::attribute) {
      if (!of.IsFieldSetAndNotNull(z_index)) {
        throw InputError(fmt::format("{}: z_field '{}' is null (z: attribute)", where(f.fid), in_.z_field));
      }
      z_const = of.GetFieldAsDouble(z_index);
    }
    std::vector<RawPart> raw;
    int polygons = 0;
    tr_ = &tr;
    collect(g, f.fid, z_const, z_geom, raw, polygons);
    // Heights from the data must be finite (z: sample leaves NaN on purpose).
    if (in_.z != ZSource::sample)
      for (const RawPart& p : raw)
        for (const Vec3& q : p.pts)
          if (!std::isfinite(q.z)) {
            bad(f.fid,
                fmt::format("non-finite height {} at ({}, {}) (z: {})", q.z, q.x, q.y,
                            in_.z == ZSource::geometry ? "geometry" : "attribute"),
                q.xy(), true);
            return;
          }

    // Reproject all parts of the feature in one call.
    std::vector<double> xs, ys;
    for (const RawPart& p : raw)
      for (const Vec3& q : p.pts) {
        xs.push_back(q.x);
        ys.push_back(q.y);
      }
    tr.apply(xs, ys, where(f.fid));
    std::size_t k = 0;
    for (RawPart& p : raw)
      for (Vec3& q : p.pts) {
        q.x = xs[k];
        q.y = ys[k];
        ++k;
      }

    std::vector<std::vector<Vec3>> rings;  // of the polygon being gathered
    bool polygon_ok = true;
    for (std::size_t i = 0; i < raw.size(); ++i) {
      RawPart& p = raw[i];
      const bool closed = p.kind != RawPart::Kind::line;
      dedupe(p.pts, closed);
      if (p.kind == RawPart::Kind::ring) {
        if (p.pts.size() < 3) {
          if (p.pts.size() < 2)
            bad(f.fid, "zero-length link", p.pts.empty() ? std::nullopt : std::optional<Vec2>(p.pts[0].xy()));
          else
            bad(f.fid, fmt::format("self-intersecting link at ({}, {})", p.pts[1].x, p.pts[1].y), p.pts[1].xy());
          polygon_ok = false;
        } else if (polygon_ok && !check(f.fid, p.pts, true)) {
          polygon_ok = false;
        }
        rings.push_back(std::move(p.pts));
        if (i + 1 == raw.size() || raw[i + 1].polygon != p.polygon) {
          if (polygon_ok) add_polygon(f.fid, std::move(rings), f);
          rings.clear();
          polygon_ok = true;
        }
        continue;
      }
      // A line that ends where it starts with one point between (A -> B -> A) returns
      // along itself: it overlaps itself, as a ring of two points would.
      if (p.kind == RawPart::Kind::closed_line && p.pts.size() == 2) {
        bad(f.fid,
            fmt::format("self-intersecting link at ({}, {}) (the line returns along itself)", p.pts[1].x,
                        p.pts[1].y),
            p.pts[1].xy());
        continue;
      }
      if (p.kind == RawPart::Kind::closed_line && p.pts.size() < 3) p.kind = RawPart::Kind::line;
      if (!check(f.fid, p.pts, p.kind == RawPart::Kind::closed_line)) continue;
      if (p.kind == RawPart::Kind::closed_line)
        add_closed_line(p.pts, f);
      else
        add_line_pieces(p.pts, f);
    }
    for (FeaturePart& part : f.parts) dedupe(part.points, part.closed);
    std::erase_if(f.parts,
                  [](const FeaturePart& part) { return part.points.size() < (part.closed ? 3u : 2u); });
    if (!f.parts.empty()) out.push_back(std::move(f));
  }

  // Features without a geometry (null or empty) are bad features; no spatial filter
  // returns them, so they are found by a scan of the geometries alone (the attribute
  // filter still applies).
  void scan_geometryless(OGRLayer& layer) {
    OGRFeatureDefn& defn = *layer.GetLayerDefn();
    std::vector<std::string> names;
    for (int i = 0; i < defn.GetFieldCount(); ++i) names.push_back(defn.GetFieldDefn(i)->GetNameRef());
    std::vector<const char*> ignored;
    for (const auto& n : names) ignored.push_back(n.c_str());
    ignored.push_back(nullptr);
    layer.SetSpatialFilter(nullptr);
    // Attribute filters may need the fields: only skip reading them without one.
    if (in_.where.empty()) layer.SetIgnoredFields(ignored.data());
    layer.ResetReading();
    for (auto& f : layer) {
      const OGRGeometry* g = f->GetGeometryRef();
      if (g == nullptr || g->IsEmpty()) bad(f->GetFID(), g == nullptr ? "no geometry (null)" : "empty geometry");
    }
    layer.SetIgnoredFields(nullptr);
  }

  const NetworkInput& in_;
  std::string path_, layer_;
  DomainClipper clipper_;
  OGRPolygon domain_poly_;
  bool skip_;
  std::vector<std::string>* warnings_;
  const Transform* tr_ = nullptr;  // of the feature being processed
};

}  // namespace

VectorLayer read_network(const NetworkInput& in, const std::filesystem::path& base_dir,
                         const std::string& working_wkt, const std::vector<Vec2>& domain,
                         const std::string& on_bad_feature, std::vector<std::string>* warnings) {
  io_detail::ensure_gdal();
  if (on_bad_feature != "fail" && on_bad_feature != "skip") {
    throw ConfigError(fmt::format("rules.on_bad_feature: '{}' is not one of fail, skip", on_bad_feature));
  }
  const std::string path = io_detail::resolve_path(in.path, base_dir);
  io_detail::require_exists(path);
  GDALDatasetUniquePtr ds;
  {
    GdalErrorCapture errors;
    ds.reset(GDALDataset::FromHandle(
        GDALOpenEx(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr)));
    if (!ds)
      throw InputError(fmt::format("{}: GDAL cannot read it as a vector source{}", path, errors.suffix()));
  }
  OGRLayer* layer = io_detail::find_layer(*ds, path, in.layer);
  VectorLayer out;
  out.source = path;
  out.layer = layer->GetName();
  const std::string where = fmt::format("{}:{}", path, out.layer);
  if (domain.size() < 3) throw RuntimeError(fmt::format("{}: the terrain domain outline is empty", where));

  OGRFeatureDefn& defn = *layer->GetLayerDefn();
  for (int i = 0; i < defn.GetFieldCount(); ++i) {
    const OGRFieldDefn* fd = defn.GetFieldDefn(i);
    out.fields.push_back({fd->GetNameRef(), field_type(fd->GetType())});
  }
  int z_index = -1;
  if (in.z == ZSource::attribute) {
    z_index = defn.GetFieldIndex(in.z_field.c_str());
    if (in.z_field.empty() || z_index < 0) {
      std::string names;
      for (const Field& f : out.fields) names += (names.empty() ? "" : ", ") + f.name;
      throw InputError(fmt::format("{}: z_field '{}' not found (networks[{}].z_field; fields: {})", where,
                                   in.z_field, in.name, names.empty() ? "none" : names));
    }
  }

  std::string src_wkt;
  if (!in.crs.empty()) {
    src_wkt = resolve_crs(in.crs, fmt::format("networks[{}].crs", in.name));
  } else if (const OGRSpatialReference* srs = layer->GetSpatialRef(); io_detail::has_crs(srs)) {
    src_wkt = io_detail::to_wkt2(*srs);
  } else {
    throw InputError(fmt::format("{}: layer has no CRS (set networks[{}].crs)", where, in.name));
  }
  const Transform tr(src_wkt, working_wkt, where);

  NetworkReader reader(in, path, out.layer, domain, on_bad_feature, warnings);
  GdalErrorCapture errors;
  if (!in.where.empty() && layer->SetAttributeFilter(in.where.c_str()) != OGRERR_NONE) {
    throw ConfigError(fmt::format("networks[{}].where: invalid filter '{}' on {}{}", in.name, in.where, where,
                                  errors.suffix()));
  }
  // Read only what can reach the domain (the box, brought back to the layer's CRS).
  try {
    Box2 box = reader.clipper_.box();
    if (!tr.identity()) box = Transform(working_wkt, src_wkt, where).apply_bounds(box, where);
    if (box.min_x <= box.max_x && box.min_y <= box.max_y) {
      const double pad = 0.01 * std::max(box.width(), box.height()) +
                         1e-9 * std::max(std::abs(box.max_x), std::abs(box.max_y));
      layer->SetSpatialFilterRect(box.min_x - pad, box.min_y - pad, box.max_x + pad, box.max_y + pad);
    }
  } catch (const InputError&) {
    // The domain cannot be mapped back (e.g. beyond the source projection): read all.
  }
  CPLErrorReset();
  layer->ResetReading();
  for (auto& f : *layer) reader.process(*f, tr, z_index, out.fields, out.features);
  reader.scan_geometryless(*layer);
  out.skipped = std::move(reader.skipped);
  if (CPLGetLastErrorType() == CE_Failure) {
    if (!in.where.empty()) {
      throw ConfigError(fmt::format("networks[{}].where: filter '{}' failed on {}{}", in.name, in.where,
                                    where, errors.suffix()));
    }
    throw InputError(fmt::format("{}: read error{}", where, errors.suffix()));
  }
  std::stable_sort(out.features.begin(), out.features.end(),
                   [](const Feature& a, const Feature& b) { return a.fid < b.fid; });
  // A layer with features of which none reaches the terrain is most likely in another
  // CRS than it says (or than networks[].crs says): say so rather than drop it quietly.
  if (out.features.empty() && out.skipped.empty() && warnings) {
    layer->SetSpatialFilter(nullptr);
    if (const GIntBig total = layer->GetFeatureCount(TRUE); total > 0)
      warnings->push_back(
          fmt::format("{}: none of its {} feature(s) reaches the terrain domain, so network {} is "
                      "empty (is its CRS right? set networks[{}].crs if the file's is wrong)",
                      where, total, in.name, in.name));
  }
  return out;
}

}  // namespace tnm
