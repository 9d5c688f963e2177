// export_gpkg: one level of a TNModel as a GeoPackage through GDAL's GPKG driver.
//
// Layers: "terrain" (Polygon Z, one feature per triangle), one LineString Z layer per
// network (its links' chains at the level), "nodes" (Point Z) and "bridges" (Point Z).
// The file is written under a temporary name in the same directory and renamed over
// the target only when GDAL has closed it without error; each layer is written in one
// transaction (SQLite commits per statement otherwise, which is 100x slower).
#include <gdal_priv.h>
#include <ogrsf_frmts.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <climits>
#include <cstdlib>
#include <ctime>
#include <mutex>
#include <optional>
#include <set>

#include "core/error.hpp"
#include "core/log.hpp"
#include "export/exporters.hpp"
#include "export/extract_writers.hpp"
#include "export/level_extract.hpp"
#include "export/level_surface.hpp"
#include "export/merge_level.hpp"
#include "export/network_selection.hpp"
#include "export/output_file.hpp"

namespace tnm {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// GDAL reports through a per-thread handler stack: warnings go to our log, errors are
// picked up with CPLGetLastErrorMsg() and thrown.
void CPL_STDCALL log_gdal_message(CPLErr level, CPLErrorNum, const char* msg) {
  if (level == CE_Warning)
    spdlog::warn("gdal: {}", msg);
  else
    spdlog::debug("gdal: {}", msg);
}
struct GdalHandlerScope {
  GdalHandlerScope() { CPLPushErrorHandler(log_gdal_message); }
  ~GdalHandlerScope() { CPLPopErrorHandler(); }
};

// A 32-bit integer field value, NULL for kNone. Ids of one tile stay far below 2^31;
// one that does not would be silently clamped by OGR, so it is refused instead.
void set_id(OGRFeature& f, int field, std::uint32_t v) {
  if (v == kNone) {
    f.SetFieldNull(field);
    return;
  }
  if (v > static_cast<std::uint32_t>(INT_MAX))
    throw RuntimeError("export gpkg: id " + std::to_string(v) + " of field " +
                       f.GetDefnRef()->GetFieldDefn(field)->GetNameRef() +
                       " does not fit a 32-bit integer field");
  f.SetField(field, static_cast<int>(v));
}

class GpkgWriter {
 public:
  GpkgWriter(const std::filesystem::path& out, const std::string& crs_wkt)
      : out_(out), tmp_(out.string() + ".tmp." + std::to_string(::getpid()) + ".gpkg") {
    static std::once_flag registered;
    std::call_once(registered, [] { GDALAllRegister(); });
    GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GPKG");
    if (!driver) throw RuntimeError(out_.string() + ": GDAL has no GPKG driver");
    if (!crs_wkt.empty()) {
      srs_ = std::make_unique<OGRSpatialReference>();
      if (srs_->importFromWkt(crs_wkt.c_str()) != OGRERR_NONE)
        throw RuntimeError(out_.string() + ": GDAL cannot parse the model's CRS (" + crs_wkt.substr(0, 80) +
                           "...)");
      srs_->SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    } else {
      spdlog::warn("export {}: the model has no CRS; layers are written without one", out_.string());
    }
    remove_temp();
    // The tables' last_change: SOURCE_DATE_EPOCH's time when it is set, so that the
    // same job writes the same file (GDAL takes the time from OGR_CURRENT_DATE).
    if (std::getenv("SOURCE_DATE_EPOCH") && !CPLGetConfigOption("OGR_CURRENT_DATE", nullptr)) {
      const std::time_t t = output_time();
      std::tm tm{};
      gmtime_r(&t, &tm);
      char when[32];
      std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%S.000Z", &tm);
      CPLSetThreadLocalConfigOption("OGR_CURRENT_DATE", when);
      dated_ = true;
    }
    CPLErrorReset();
    ds_ = driver->Create(tmp_.c_str(), 0, 0, 0, GDT_Unknown, nullptr);
    if (!ds_) fail("cannot create " + tmp_);
  }

  ~GpkgWriter() {
    if (ds_) GDALClose(ds_);
    if (dated_) CPLSetThreadLocalConfigOption("OGR_CURRENT_DATE", nullptr);
    if (!committed_) remove_temp();
  }

  OGRLayer* create_layer(const std::string& name, OGRwkbGeometryType type,
                         const std::vector<std::pair<std::string, OGRFieldType>>& fields) {
    CPLErrorReset();
    OGRLayer* layer = ds_->CreateLayer(name.c_str(), srs_.get(), type, nullptr);
    if (!layer) fail("cannot create layer " + name);
    for (const auto& [fname, ftype] : fields) {
      OGRFieldDefn defn(fname.c_str(), ftype);
      if (layer->CreateField(&defn) != OGRERR_NONE)
        fail("cannot create field " + fname + " of layer " + name);
    }
    return layer;
  }

  void begin(const std::string& layer) {
    if (ds_->StartTransaction() != OGRERR_NONE) fail("cannot start a transaction for layer " + layer);
  }
  void end(const std::string& layer) {
    if (ds_->CommitTransaction() != OGRERR_NONE) fail("cannot commit layer " + layer);
  }
  void insert(OGRLayer* layer, OGRFeature& f) {
    f.SetFID(OGRNullFID);
    if (layer->CreateFeature(&f) != OGRERR_NONE)
      fail("cannot write a feature of layer " + std::string(layer->GetName()));
  }

  void commit() {
    CPLErrorReset();
    GDALDataset* ds = ds_;
    ds_ = nullptr;
    GDALClose(ds);  // returns void in GDAL 3.6; a failed flush shows as the last error
    if (CPLGetLastErrorType() == CE_Failure) fail("cannot finish " + tmp_);
    std::error_code ec;
    std::filesystem::rename(tmp_, out_, ec);
    if (ec) fail("cannot rename " + tmp_ + " (" + ec.message() + ")");
    committed_ = true;
  }

  [[noreturn]] void fail(const std::string& what) const {
    const std::string gdal = CPLGetLastErrorMsg();
    throw RuntimeError(out_.string() + ": " + what + (gdal.empty() ? "" : " (" + gdal + ")"));
  }

 private:
  void remove_temp() const {
    for (const char* suffix : {"", "-journal", "-wal", "-shm"}) std::remove((tmp_ + suffix).c_str());
  }

  std::filesystem::path out_;
  std::string tmp_;
  std::unique_ptr<OGRSpatialReference> srs_;
  GDALDataset* ds_ = nullptr;
  bool dated_ = false;  // OGR_CURRENT_DATE set for this thread
  bool committed_ = false;
};

OGRLayer* create_terrain_layer(GpkgWriter& w) {
  return w.create_layer("terrain", wkbPolygon25D, {{"level", OFTInteger}, {"triangle", OFTInteger}});
}

void write_terrain(GpkgWriter& w, OGRLayer* layer, const LevelSurface& s) {
  w.begin("terrain");
  OGRFeature f(layer->GetLayerDefn());
  f.SetField(0, s.level);
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    auto ring = std::make_unique<OGRLinearRing>();
    ring->setNumPoints(4);
    for (int i = 0; i < 4; ++i) {
      const Vec3& v = s.vertices[s.triangles[t][i % 3]];
      ring->setPoint(i, v.x, v.y, v.z);
    }
    auto poly = std::make_unique<OGRPolygon>();
    poly->addRingDirectly(ring.release());
    f.SetGeometryDirectly(poly.release());
    if (t > static_cast<std::size_t>(INT_MAX))
      throw RuntimeError("export gpkg: triangle " + std::to_string(t) +
                         " does not fit a 32-bit integer field");
    f.SetField(1, static_cast<int>(t));
    w.insert(layer, f);
  }
  w.end("terrain");
}

// Column names of a network layer: the fixed ones, then the input fields, renamed with
// a suffix where they would clash (SQLite compares column names case-insensitively,
// and "fid"/"geom" are the GeoPackage's own columns).
std::vector<std::string> network_column_names(const ExtractNetwork& net, bool tiled) {
  std::set<std::string> used = {"fid", "geom", "link_id", "from_node", "to_node", "feature", "part"};
  if (tiled) used.insert("tile");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < net.fields.size(); ++i) {
    const std::string base = net.fields[i].name.empty() ? "field_" + std::to_string(i) : net.fields[i].name;
    std::string name = base;
    for (int k = 2; used.count(lower(name)); ++k) name = base + "_" + std::to_string(k);
    if (name != net.fields[i].name)
      spdlog::warn("export gpkg: network {}: input field '{}' written as '{}'", net.name, net.fields[i].name,
                   name);
    used.insert(lower(name));
    out.push_back(name);
  }
  return out;
}

// Sets an input attribute (kept as text in Link::values) with its field's type; an
// empty value is NULL. Returns false (and leaves NULL) for a number that does not parse.
bool set_attribute(OGRFeature& f, int field, Field::Type type, const std::string& value) {
  if (value.empty()) {
    f.SetFieldNull(field);
    return true;
  }
  const char* b = value.data();
  const char* e = b + value.size();
  switch (type) {
    case Field::Type::string:
      f.SetField(field, value.c_str());
      return true;
    case Field::Type::integer: {
      std::int64_t v = 0;
      const auto r = std::from_chars(b, e, v);
      if (r.ec != std::errc() || r.ptr != e) break;
      f.SetField(field, static_cast<GIntBig>(v));
      return true;
    }
    case Field::Type::real: {
      double v = 0;
      const auto r = std::from_chars(b, e, v);
      if (r.ec != std::errc() || r.ptr != e) break;
      f.SetField(field, v);
      return true;
    }
  }
  f.SetFieldNull(field);
  return false;
}

// A tiled export puts a "tile" column (the tile's name) before the fixed ones; `tile`
// is null for a single-model export. Columns of the other fields shift by one.
using Columns = std::vector<std::pair<std::string, OGRFieldType>>;
Columns with_tile_column(bool tiled, Columns c) {
  if (tiled) c.insert(c.begin(), {"tile", OFTString});
  return c;
}

OGRLayer* create_network_layer(GpkgWriter& w, const ExtractNetwork& net, bool tiled) {
  Columns fields = with_tile_column(tiled, {{"link_id", OFTInteger},
                                            {"from_node", OFTInteger},
                                            {"to_node", OFTInteger},
                                            {"feature", OFTInteger64},
                                            {"part", OFTInteger}});
  const auto names = network_column_names(net, tiled);
  for (std::size_t i = 0; i < net.fields.size(); ++i) {
    const Field::Type t = net.fields[i].type;
    fields.push_back({names[i], t == Field::Type::integer ? OFTInteger64
                                : t == Field::Type::real  ? OFTReal
                                                          : OFTString});
  }
  return w.create_layer(net.name, wkbLineString25D, fields);
}

// Writes a network's links; counts per field the values that are not numbers of the
// field's type into `bad` (warned about once, by warn_bad).
void write_links(GpkgWriter& w, OGRLayer* layer, const LevelExtract& x, const ExtractNetwork& net,
                 std::vector<std::size_t>& bad) {
  const int base = x.tiled ? 1 : 0;
  OGRFeature f(layer->GetLayerDefn());
  bad.assign(net.fields.size(), 0);
  for (const ExtractLink& link : net.links) {
    if (x.tiled) f.SetField(0, x.tiles.at(link.tile).c_str());
    set_id(f, base + 0, link.id);
    set_id(f, base + 1, link.from);
    set_id(f, base + 2, link.to);
    f.SetField(base + 3, static_cast<GIntBig>(link.feature));
    set_id(f, base + 4, link.part);
    for (std::size_t i = 0; i < net.fields.size(); ++i) {
      const int field = static_cast<int>(base + 5 + i);
      if (i >= link.values.size())
        f.SetFieldNull(field);
      else if (!set_attribute(f, field, net.fields[i].type, link.values[i]))
        ++bad[i];
    }
    if (link.points.size() >= 2) {
      auto line = std::make_unique<OGRLineString>();
      line->setNumPoints(static_cast<int>(link.points.size()));
      for (std::size_t i = 0; i < link.points.size(); ++i) {
        const Vec3& p = link.points[i];
        line->setPoint(static_cast<int>(i), p.x, p.y, p.z);
      }
      f.SetGeometryDirectly(line.release());
    } else {
      f.SetGeometryDirectly(nullptr);
    }
    w.insert(layer, f);
  }
}

void warn_bad(const ExtractNetwork& net, const std::vector<std::size_t>& bad) {
  for (std::size_t i = 0; i < bad.size() && i < net.fields.size(); ++i)
    if (bad[i])
      spdlog::warn("export gpkg: network {} field {}: {} values are not {} numbers, written as NULL",
                   net.name, net.fields[i].name, bad[i],
                   net.fields[i].type == Field::Type::integer ? "integer" : "real");
}

OGRLayer* create_nodes_layer(GpkgWriter& w, bool tiled) {
  return w.create_layer(
      "nodes", wkbPoint25D,
      with_tile_column(
          tiled, {{"network", OFTString}, {"node_id", OFTInteger}, {"kind", OFTString}, {"own_z", OFTReal}}));
}

void write_nodes(GpkgWriter& w, OGRLayer* layer, const LevelExtract& x) {
  const int base = x.tiled ? 1 : 0;
  OGRFeature f(layer->GetLayerDefn());
  // Tile by tile (the order of a one-pass export), each tile's networks in order.
  std::vector<std::size_t> at(x.networks.size(), 0);
  for (std::uint32_t tile = 0; tile < std::max<std::size_t>(x.tiles.size(), 1); ++tile) {
    if (x.tiled) f.SetField(0, x.tiles.at(tile).c_str());
    for (std::size_t n = 0; n < x.networks.size(); ++n) {
      const ExtractNetwork& net = x.networks[n];
      f.SetField(base + 0, net.name.c_str());
      for (; at[n] < net.nodes.size() && net.nodes[at[n]].tile == tile; ++at[n]) {
        const ExtractNode& node = net.nodes[at[n]];
        set_id(f, base + 1, node.id);
        f.SetField(base + 2, to_string(node.kind));
        if (node.has_own_z)
          f.SetField(base + 3, node.own_z);
        else
          f.SetFieldNull(base + 3);
        if (node.has_position)
          f.SetGeometryDirectly(new OGRPoint(node.position.x, node.position.y, node.z()));
        else
          f.SetGeometryDirectly(nullptr);
        w.insert(layer, f);
      }
    }
  }
}

OGRLayer* create_bridges_layer(GpkgWriter& w, bool tiled) {
  return w.create_layer("bridges", wkbPoint25D,
                        with_tile_column(tiled, {{"upper_network", OFTString},
                                                 {"upper_node", OFTInteger},
                                                 {"lower_network", OFTString},
                                                 {"lower_node", OFTInteger},
                                                 {"deck_z", OFTReal},
                                                 {"water_z", OFTReal}}));
}

void write_bridges(GpkgWriter& w, OGRLayer* layer, const LevelExtract& x) {
  const int base = x.tiled ? 1 : 0;
  const auto set_network = [&](OGRFeature& f, int field, const std::optional<std::string>& n) {
    if (n)
      f.SetField(field, n->c_str());
    else
      f.SetFieldNull(field);
  };
  OGRFeature f(layer->GetLayerDefn());
  for (const ExtractBridge& b : x.bridges) {
    if (x.tiled) f.SetField(0, x.tiles.at(b.tile).c_str());
    set_network(f, base + 0, b.upper_network);
    set_id(f, base + 1, b.upper_node);
    set_network(f, base + 2, b.lower_network);
    set_id(f, base + 3, b.lower_node);
    f.SetField(base + 4, b.deck_z);
    f.SetField(base + 5, b.water_z);
    // The point is the deck: the bridge vertex's position at the upper network's z.
    if (b.has_position)
      f.SetGeometryDirectly(new OGRPoint(b.xy.x, b.xy.y, b.deck_z));
    else
      f.SetGeometryDirectly(nullptr);
    w.insert(layer, f);
  }
}

// Layer names are SQLite table names: unique case-insensitively, and not the fixed
// layers' or the GeoPackage's own ("gpkg_*", "rtree_*").
void check_layer_names(const std::vector<ExtractNetwork>& nets) {
  std::set<std::string> used = {"terrain", "nodes", "bridges"};
  for (const ExtractNetwork& net : nets) {
    const std::string& name = net.name;
    const std::string l = lower(name);
    if (name.empty() || l.rfind("gpkg_", 0) == 0 || l.rfind("rtree_", 0) == 0 || l.rfind("sqlite_", 0) == 0 ||
        !used.insert(l).second)
      throw ConfigError(
          "export gpkg: network name '" + name +
          "' cannot be a layer name (empty, reserved, or clashes with another layer: terrain, nodes, "
          "bridges and the network names must differ ignoring case)");
  }
}

}  // namespace

void write_gpkg(const LevelExtract& x, const std::filesystem::path& out) {
  check_layer_names(x.networks);
  GdalHandlerScope handler;
  GpkgWriter w(out, x.crs_wkt);
  OGRLayer* terrain = create_terrain_layer(w);
  std::vector<OGRLayer*> layers;
  for (const ExtractNetwork& net : x.networks) layers.push_back(create_network_layer(w, net, x.tiled));
  OGRLayer* nodes = create_nodes_layer(w, x.tiled);
  OGRLayer* bridges = create_bridges_layer(w, x.tiled);
  write_terrain(w, terrain, x.surface);
  for (std::size_t n = 0; n < x.networks.size(); ++n) {
    std::vector<std::size_t> bad;
    w.begin(x.networks[n].name);
    write_links(w, layers[n], x, x.networks[n], bad);
    w.end(x.networks[n].name);
    warn_bad(x.networks[n], bad);
  }
  w.begin("nodes");
  write_nodes(w, nodes, x);
  w.end("nodes");
  w.begin("bridges");
  write_bridges(w, bridges, x);
  w.end("bridges");
  w.commit();
}

void export_gpkg(const TNModel& model, const ExportOptions& opt, const std::filesystem::path& out) {
  check_export_level(model, opt.level);
  ExtractOptions eo;
  eo.level = opt.level;
  eo.networks = opt.networks;
  write_gpkg(extract_level(model, eo), out);
}

void export_gpkg(const ExportTiles& tiles, const ExportOptions& opt, const std::filesystem::path& out) {
  ExtractOptions eo;
  eo.level = opt.level;
  eo.networks = opt.networks;
  write_gpkg(extract_level(tiles, eo), out);
}

void export_gpkg(const std::vector<std::filesystem::path>& tile_files, const ExportOptions& opt,
                 const std::filesystem::path& out) {
  export_gpkg(tiles_from_files(tile_files, opt.level), opt, out);
}

void export_gpkg(const std::vector<const TNModel*>& tiles, const ExportOptions& opt,
                 const std::filesystem::path& out) {
  export_gpkg(tiles_from_models(tiles), opt, out);
}

}  // namespace tnm
