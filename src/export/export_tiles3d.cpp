// export_tiles3d: a 3D Tiles 1.1 tileset over every tile and level of a store
// (https://docs.ogc.org/cs/22-025r4/22-025r4.html): tileset.json plus one glb per
// (tile, level), streamed tile by tile.
//
// Tree (refine REPLACE):  root (no content)
//                          ├─ tile 0_0 level 0 ─ level 1 ─ ... ─ level N
//                          ├─ tile 1_0 level 0 ─ ...
// geometricError of a (tile, level k) node is the certified ε_k: the vertical error
// of showing level k instead of the full model; the finest level has ε_N = 0.
// Bounding volumes are oriented boxes in ECEF. A box is the min/max of the actual
// vertex positions along the east/north/up axes of a frame at the tile, so it
// contains their convex hull, hence every (flat, ECEF) triangle; the box of level k
// also holds every finer level's vertices, so a node's box contains its children.
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/error.hpp"
#include "export/exporters.hpp"
#include "export/level_surface.hpp"
#include "export/network_lines.hpp"
#include "export/network_selection.hpp"
#include "export/output_dir.hpp"
#include "export/output_file.hpp"
#include "export/write_glb.hpp"
#include "geo/ecef.hpp"
#include "io/crs.hpp"

namespace tnm {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

Vec3 add(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 sub(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 scale(const Vec3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

// Float32 positions relative to a centre at most a few hundred km away round by
// well under a centimetre; the pad covers that and keeps flat tiles' boxes non-degenerate.
constexpr double kPad = 1.0;

struct Extent {
  double lo[3] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                  std::numeric_limits<double>::infinity()};
  double hi[3] = {-lo[0], -lo[1], -lo[2]};
  bool empty() const { return !(lo[0] <= hi[0]); }
  void add(const double p[3]) {
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::min(lo[i], p[i]);
      hi[i] = std::max(hi[i], p[i]);
    }
  }
  void add(const Extent& e) {
    if (!e.empty()) {
      add(e.lo);
      add(e.hi);
    }
  }
};

// An east/north/up frame in ECEF; boxes are extents along its axes.
struct Frame {
  Vec3 origin, axis[3];
  static Frame at(const Vec3& ecef) {
    const Vec3 g = geodetic_from_ecef(ecef);
    const EnuFrame f = enu_frame(g.x, g.y, g.z);
    return {f.origin, {f.east, f.north, f.up}};
  }
  void add(Extent& e, const Vec3& p) const {
    const Vec3 d = sub(p, origin);
    const double q[3] = {dot(d, axis[0]), dot(d, axis[1]), dot(d, axis[2])};
    e.add(q);
  }
};

struct Box {
  Vec3 center, half[3];
  json to_json() const {
    json a = json::array({center.x, center.y, center.z});
    for (const Vec3& h : half) {
      a.push_back(h.x);
      a.push_back(h.y);
      a.push_back(h.z);
    }
    return json{{"box", a}};
  }
  double diagonal() const {
    return 2 * std::sqrt(dot(half[0], half[0]) + dot(half[1], half[1]) + dot(half[2], half[2]));
  }
};

Box make_box(const Frame& f, const Extent& e) {
  Box b;
  b.center = f.origin;
  for (int i = 0; i < 3; ++i) {
    b.center = add(b.center, scale(f.axis[i], 0.5 * (e.lo[i] + e.hi[i])));
    b.half[i] = scale(f.axis[i], 0.5 * (e.hi[i] - e.lo[i]) + kPad);
  }
  return b;
}

// Not "L" + std::to_string(k): GCC 12 gives a false -Wrestrict warning on that.
std::string level_dir(std::size_t k) {
  std::string s = std::to_string(k);
  s.insert(s.begin(), 'L');
  return s;
}

}  // namespace

Tiles3dStats export_tiles3d(const ExportTiles& tiles, const ExportOptions& opt,
                            const std::vector<double>& level_errors, const fs::path& dir) {
  if (tiles.size() == 0) throw ConfigError("export: no tiles for the tileset");
  OutputDir outdir(dir, "tileset.json");
  const fs::path tmp = outdir.path();
  const std::string what = dir.string();
  std::vector<double> errors = level_errors;
  std::optional<GltfFrame> frame;
  std::string crs_wkt, first_name;
  GlbMeta meta;
  Tiles3dStats stats;
  json children = json::array();
  std::vector<Box> tile_boxes;

  tiles.for_each([&](std::size_t i, const TNModel& m) {
    const std::string& name = tiles.names[i];
    const auto selected = select_networks(m, opt.networks);
    if (i == 0) {
      first_name = name;
      crs_wkt = m.crs_wkt;
      frame.emplace(GltfFrame::ecef(
          crs_wkt, what,
          opt.ellipsoidal_heights ? GltfFrame::Heights::ellipsoidal : GltfFrame::Heights::orthometric));
      try {
        meta.crs_name = crs_name(crs_wkt);
      } catch (const Error&) {
        meta.crs_name = "unknown";
      }
      if (errors.empty())
        for (const Level& l : m.levels) errors.push_back(l.tolerance);
      if (errors.empty()) throw RuntimeError(what + ": tile " + name + " has no level");
      for (std::size_t k = 0; k < errors.size(); ++k) fs::create_directories(tmp / "content" / level_dir(k));
    } else if (m.crs_wkt != crs_wkt) {
      throw RuntimeError(what + ": tile " + name + " has a different CRS than tile " + first_name);
    }
    if (m.levels.size() != errors.size())
      throw RuntimeError(what + ": tile " + name + " has " + std::to_string(m.levels.size()) +
                         " levels, expected " + std::to_string(errors.size()) + " (the manifest's levels)");
    const std::size_t nlev = errors.size();
    std::vector<Extent> ext(nlev);
    std::optional<Frame> tf;
    for (std::size_t k = 0; k < nlev; ++k) {
      GlbContent c = glb_content(level_surface(m, k), network_lines(m, k, selected), *frame,
                                 what + ": tile " + name + " level " + std::to_string(k));
      if (!tf) tf = Frame::at(c.center);
      for (const Vec3& p : c.positions) tf->add(ext[k], p);
      for (const NetworkLines& n : c.networks)
        for (const Vec3& p : n.points) tf->add(ext[k], p);
      meta.tolerance = errors[k];
      stats.bytes += write_glb(c, meta, tmp / "content" / level_dir(k) / (name + ".glb")).bytes;
      ++stats.contents;
    }
    // Finest first, so each node's box also holds its children's content.
    for (std::size_t k = nlev - 1; k-- > 0;) ext[k].add(ext[k + 1]);
    json node;
    for (std::size_t k = nlev; k-- > 0;) {
      json n = {{"boundingVolume", make_box(*tf, ext[k]).to_json()},
                {"geometricError", errors[k]},
                {"refine", "REPLACE"},
                {"content", {{"uri", "content/" + level_dir(k) + "/" + name + ".glb"}}}};
      if (k + 1 < nlev) n["children"] = json::array({std::move(node)});
      node = std::move(n);
    }
    tile_boxes.push_back(make_box(*tf, ext[0]));
    children.push_back(std::move(node));
    ++stats.tiles;
  });

  // The root's box holds every tile box's corners (so their contents), in a frame at
  // the mean of the tile boxes' centres.
  Vec3 mean;
  for (const Box& b : tile_boxes) mean = add(mean, scale(b.center, 1.0 / tile_boxes.size()));
  const Frame rf = Frame::at(mean);
  Extent re;
  for (const Box& b : tile_boxes)
    for (int c = 0; c < 8; ++c) {
      Vec3 p = b.center;
      for (int i = 0; i < 3; ++i) p = add(p, scale(b.half[i], (c >> i) & 1 ? 1.0 : -1.0));
      rf.add(re, p);
    }
  const Box root_box = make_box(rf, re);
  const double root_error = std::max(2 * errors.front(), root_box.diagonal());
  json levels = json::array();
  for (double e : errors) levels.push_back(e);
  const json tileset = {
      {"asset", {{"version", "1.1"}, {"generator", "tnm"}}},
      {"geometricError", root_error},
      {"extras", {{"tnm", {{"crs", meta.crs_name}, {"tiles", stats.tiles}, {"level_errors", levels}}}}},
      {"root",
       {{"boundingVolume", root_box.to_json()},
        {"geometricError", root_error},
        {"refine", "REPLACE"},
        {"children", std::move(children)}}}};
  const std::string text = tileset.dump(1) + "\n";
  OutputFile f(tmp / "tileset.json");
  f.write(text);
  f.commit();
  stats.bytes += text.size();
  stats.levels = errors.size();
  outdir.commit();
  return stats;
}

Tiles3dStats export_tiles3d(const std::vector<fs::path>& tile_files, const ExportOptions& opt,
                            const std::vector<double>& level_errors, const fs::path& dir) {
  return export_tiles3d(tiles_from_files(tile_files), opt, level_errors, dir);
}

}  // namespace tnm
