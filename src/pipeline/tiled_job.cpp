#include "pipeline/tiled_job.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <unordered_map>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>

#include "config/config_to_yaml.hpp"
#include "construct/build_finest_level.hpp"
#include "construct/sample_heights.hpp"
#include "construct/tile_support.hpp"
#include "core/checksum.hpp"
#include "core/error.hpp"
#include "core/timer.hpp"
#include "decimate/build_levels.hpp"
#include "export/exporters.hpp"
#include "export/store_export.hpp"
#include "io/readers.hpp"
#include "model/checks.hpp"
#include "partition/border_profile.hpp"
#include "partition/cut_polyline.hpp"
#include "store/border_file.hpp"
#include "store/manifest.hpp"
#include "store/tile_file.hpp"

namespace tnm {
namespace fs = std::filesystem;
namespace {

// Terrain samples in a window, over every terrain input (in config order).
std::vector<Vec3> window_samples(const JobConfig& cfg, const JobPlan& plan, const Box2& window) {
  std::vector<Vec3> out;
  for (const auto& t : cfg.terrain) {
    TerrainSamples s = read_terrain_window(t, cfg.file.parent_path(), plan.wkt, window, cfg.rules.on_bad_sample);
    out.insert(out.end(), s.points.begin(), s.points.end());
  }
  return out;
}

// Samples this close to a grid line are on it: they become border points, and no tile
// takes them as its own samples (so no sliver next to a border point).
double snap_eps(const JobPlan& plan) { return 1e-9 * std::max(plan.scheme.size_x, plan.scheme.size_y); }

double margin(const JobConfig& cfg, const JobPlan& plan) {
  return std::max(cfg.tiling.halo, 4 * plan.post_spacing);
}

// Heights at query points, answered tile by tile from the tile's window plus a
// margin: the grouping depends on the plan only, so the answers are deterministic.
HeightSampler make_sampler(const JobConfig& cfg, const JobPlan& plan) {
  return [&cfg, &plan](std::span<const Vec2> q) {
    std::vector<double> z(q.size(), std::nan(""));
    std::map<TileKey, std::vector<std::size_t>> groups;
    for (std::size_t i = 0; i < q.size(); ++i) groups[plan.scheme.tile_of(q[i].x, q[i].y)].push_back(i);
    for (const auto& [key, idx] : groups) {
      Box2 win;
      for (std::size_t i : idx) win.expand(q[i].x, q[i].y);
      win.expand(plan.scheme.tile_box(key));
      const auto samples = window_samples(cfg, plan, win.inflated(margin(cfg, plan)));
      if (samples.size() < 3) continue;
      std::vector<Vec2> qq;
      for (std::size_t i : idx) qq.push_back(q[i]);
      const auto h = sample_heights(samples, qq);
      for (std::size_t j = 0; j < idx.size(); ++j) z[idx[j]] = h[j];
    }
    return z;
  };
}

struct BorderPoint {
  Vec3 p;
  std::uint8_t flags;
};

// Which interior grid line(s) a point lies on exactly: the borders it belongs to.
std::vector<BorderKey> borders_of_point(const TilingScheme& s, Vec2 p) {
  std::vector<BorderKey> out;
  const TileKey k = s.tile_of(p.x, p.y);
  const bool on_v = p.x == s.line_x(k.col) || p.x == s.line_x(k.col + 1);
  const bool on_h = p.y == s.line_y(k.row) || p.y == s.line_y(k.row + 1);
  if (on_v) {
    const int c = p.x == s.line_x(k.col) ? k.col : k.col + 1;
    out.push_back({BorderAxis::vertical, c, k.row});
    if (p.y == s.line_y(k.row) && k.row > 0) out.push_back({BorderAxis::vertical, c, k.row - 1});
  }
  if (on_h) {
    const int r = p.y == s.line_y(k.row) ? k.row : k.row + 1;
    out.push_back({BorderAxis::horizontal, k.col, r});
    if (p.x == s.line_x(k.col) && k.col > 0) out.push_back({BorderAxis::horizontal, k.col - 1, r});
  }
  return out;
}

// Networks cut into per-tile pieces, and the network points each border must carry.
struct CutNetworks {
  std::map<TileKey, std::vector<NetworkData>> tiles;
  std::map<BorderKey, std::vector<BorderPoint>> border_points;
};

CutNetworks cut_networks(const std::vector<NetworkData>& nets, const TilingScheme& s) {
  CutNetworks out;
  auto tile_nets = [&](const TileKey& k) -> std::vector<NetworkData>& {
    auto [it, inserted] = out.tiles.try_emplace(k);
    if (inserted)
      for (const auto& n : nets) {
        NetworkData d;
        d.input = n.input;
        d.layer.source = n.layer.source;
        d.layer.layer = n.layer.layer;
        d.layer.fields = n.layer.fields;
        it->second.push_back(std::move(d));
      }
    return it->second;
  };
  // Every tile gets every network (empty where none runs), with the layer's schema.
  for (const TileKey& k : s.tiles()) tile_nets(k);
  for (std::size_t ni = 0; ni < nets.size(); ++ni)
    for (const Feature& f : nets[ni].layer.features)
      for (const FeaturePart& part : f.parts) {
        const auto pieces = cut_polyline(s, part.points, part.closed);
        for (std::size_t pi = 0; pi < pieces.size(); ++pi) {
          const PolylinePiece& pc = pieces[pi];
          auto& layer = tile_nets(pc.tile)[ni].layer;
          if (layer.features.empty() || layer.features.back().fid != f.fid) {
            Feature nf;
            nf.fid = f.fid;
            nf.values = f.values;
            layer.features.push_back(std::move(nf));
          }
          FeaturePart fp;
          fp.points = pc.points;
          fp.closed = pc.closed || (pieces.size() == 1 && part.closed);
          fp.clipped_start = pc.starts_at_border || (pi == 0 && part.clipped_start);
          fp.clipped_end = pc.ends_at_border || (pi + 1 == pieces.size() && part.clipped_end);
          layer.features.back().parts.push_back(std::move(fp));
          // Network points on grid lines are locked border points of every border they touch.
          for (const Vec3& p : pc.points)
            for (const BorderKey& b : borders_of_point(s, p.xy()))
              out.border_points[b].push_back({p, static_cast<std::uint8_t>(kPointBorder | kPointLocked)});
        }
      }
  return out;
}

// The corner vertex at a grid corner inside the data: z interpolated from the samples
// around it (lake level inside a lake). Returns nullopt outside the data.
std::optional<Vec3> corner_vertex(const JobConfig& cfg, const JobPlan& plan, const LakeLevels& lakes, Vec2 c) {
  // Inside or on the data outline only (a corner on the domain edge is usually a post).
  bool inside = false, on_outline = false;
  const auto& o = plan.outline;
  const double eps = snap_eps(plan);
  for (std::size_t i = 0, j = o.size() - 1; i < o.size(); j = i++) {
    if ((o[i].y > c.y) != (o[j].y > c.y) &&
        c.x < (o[j].x - o[i].x) * (c.y - o[i].y) / (o[j].y - o[i].y) + o[i].x)
      inside = !inside;
    on_outline = on_outline || distance2_point_segment(c, o[i], o[j]) <= eps * eps;
  }
  inside = inside || on_outline;
  if (!inside) return std::nullopt;
  const double m = margin(cfg, plan);
  const auto samples = window_samples(cfg, plan, Box2{c.x, c.y, c.x, c.y}.inflated(m));
  if (samples.size() < 3) return std::nullopt;
  const Vec2 q[1] = {c};
  double z = sample_heights(samples, q)[0];
  if (const auto lv = lakes.level_at(c)) z = *lv;
  return Vec3{c.x, c.y, z};
}

BorderData build_border(const JobConfig& cfg, const JobPlan& plan, const LakeLevels& lakes, const BorderKey& key,
                        const std::map<std::pair<int, int>, std::optional<Vec3>>& corners,
                        const std::vector<BorderPoint>& net_points) {
  const auto [a, b] = border_segment(plan.scheme, key);
  const bool vertical = key.axis == BorderAxis::vertical;
  const double m = margin(cfg, plan);
  Box2 strip{std::min(a.x, b.x), std::min(a.y, b.y), std::max(a.x, b.x), std::max(a.y, b.y)};
  strip = strip.inflated(m);
  std::vector<Vec3> samples = window_samples(cfg, plan, strip);
  for (auto& p : samples)
    if (const auto lv = lakes.level_at(p.xy())) p.z = *lv;
  std::vector<BorderPoint> pts;
  const double len = vertical ? b.y - a.y : b.x - a.x;
  const double eps = 1e-9 * std::max(len, 1.0);
  for (const Vec3& p : line_vertices(samples, a, b, snap_eps(plan))) {
    const double s = vertical ? p.y - a.y : p.x - a.x;
    if (s <= eps || s >= len - eps) continue;  // the ends are the corners'
    pts.push_back({p, kPointBorder});
  }
  for (const auto& np : net_points) pts.push_back(np);
  // The corners at the two ends.
  const int c0 = key.col, r0 = key.row;
  const std::pair<int, int> ends[2] = {{c0, r0}, vertical ? std::pair{c0, r0 + 1} : std::pair{c0 + 1, r0}};
  for (const auto& e : ends) {
    const auto it = corners.find(e);
    if (it != corners.end() && it->second)
      pts.push_back({*it->second, static_cast<std::uint8_t>(kPointBorder | kPointCorner | kPointLocked)});
  }
  auto along = [&](const BorderPoint& p) { return vertical ? p.p.y : p.p.x; };
  std::stable_sort(pts.begin(), pts.end(), [&](const BorderPoint& u, const BorderPoint& v) {
    if (along(u) != along(v)) return along(u) < along(v);
    return (u.flags & kPointLocked) > (v.flags & kPointLocked);
  });
  BorderData out;
  out.name = key.name();
  for (const auto& p : pts) {
    if (!out.points.empty() && along(p) - (vertical ? out.points.back().y : out.points.back().x) <= eps) {
      out.flags.back() |= p.flags;  // duplicate position: keep the first (locked first)
      continue;
    }
    out.points.push_back(p.p);
    out.flags.push_back(p.flags);
  }
  if (!out.points.empty()) {  // the ends of the border's data are locked
    out.flags.front() |= kPointLocked;
    out.flags.back() |= kPointLocked;
  }
  std::vector<double> s, z;
  std::vector<std::uint8_t> locked;
  for (std::size_t i = 0; i < out.points.size(); ++i) {
    s.push_back(vertical ? out.points[i].y : out.points[i].x);
    z.push_back(out.points[i].z);
    locked.push_back((out.flags[i] & kPointLocked) ? 1 : 0);
  }
  out.min_level = decimate_profile(s, z, locked, cfg.levels.tolerances);
  if (!out.points.empty())
    spdlog::debug("border {}: {} points, from ({}, {}) to ({}, {})", out.name, out.points.size(), out.points.front().x,
                  out.points.front().y, out.points.back().x, out.points.back().y);
  return out;
}

struct TileResult {
  TileKey key;
  ManifestTile entry;             // file empty: the tile holds no data and has no file
  std::size_t samples = 0;
  double seconds = 0;
  // Border points (border index in plan.borders, point index) whose scheduled removal
  // could not be made within the level's tolerance in this tile.
  std::vector<std::pair<std::size_t, std::size_t>> vetoes;
};

TileResult build_tile(const JobConfig& cfg, const JobPlan& plan, const LakeLevels& lakes, const TileKey& key,
                      const std::vector<NetworkData>& nets, const std::vector<const BorderData*>& borders,
                      const std::vector<std::size_t>& border_ids, const fs::path& store) {
  Timer t;
  const Box2 box = plan.scheme.tile_box(key);
  TerrainSamples terrain;
  const double eps = snap_eps(plan);
  for (const Vec3& p : window_samples(cfg, plan, box))
    if (p.x > box.min_x + eps && p.x < box.max_x - eps && p.y > box.min_y + eps && p.y < box.max_y - eps) {
      // Lakes are cut into open pieces at tile borders, so construction cannot see
      // them as rings here: their interior samples are set (or dropped) against the
      // whole lakes, exactly as the border pass does for its strips.
      Vec3 q = p;
      std::uint8_t flags = kPointTerrain;
      if (const auto lv = lakes.level_at(p.xy())) {
        if (cfg.rules.lakes_drop_interior) continue;
        q.z = *lv;
        flags |= kPointLake;
      }
      terrain.points.push_back(q);
      terrain.point_flags.push_back(flags);
    }
  // Border points of the four borders; corners come twice (two borders) and once is kept.
  // A point its border keeps at every level (min_level 0: ends, corners, link crossings
  // and what the profile needs) is locked; the others are removed at the level their
  // border's keep-set drops them, identically in both tiles.
  struct BorderRef {
    std::size_t border, index;
    std::uint8_t min_level;
  };
  std::map<std::pair<double, double>, BorderRef> seen;
  for (std::size_t bi = 0; bi < borders.size(); ++bi) {
    const BorderData* b = borders[bi];
    for (std::size_t i = 0; i < b->points.size(); ++i) {
      const Vec3& p = b->points[i];
      if (!seen.emplace(std::pair{p.x, p.y}, BorderRef{border_ids[bi], i, b->min_level[i]}).second) continue;
      terrain.points.push_back(p);
      std::uint8_t flags = b->flags[i];
      if (b->min_level[i] == 0) flags |= kPointLocked;
      terrain.point_flags.push_back(flags);
    }
  }
  TileResult res;
  res.key = key;
  res.samples = terrain.points.size();
  if (terrain.points.size() < 3) return res;  // a tile without data: nothing to write
  terrain.domain = {{box.min_x, box.min_y}, {box.max_x, box.min_y}, {box.max_x, box.max_y}, {box.min_x, box.max_y}};
  TNModel model = build_finest_level(terrain, nets, cfg.rules, plan.wkt);
  terrain = TerrainSamples{};
  // min_level m (coarsest level keeping the point, 0 = coarsest) is removed in level
  // m - 1, which is built step (levels - m) counted from the finest.
  const std::size_t count = cfg.levels.tolerances.size();
  std::vector<std::uint32_t> remove_at(model.points.size(), kNone);
  for (std::size_t v = 0; v < model.points.size(); ++v) {
    if (!(model.points.flags(static_cast<VertexId>(v)) & kPointBorder)) continue;
    const Vec3& p = model.points.points()[v];
    const auto it = seen.find({p.x, p.y});
    if (it != seen.end() && it->second.min_level > 0 && it->second.min_level <= count)
      remove_at[v] = static_cast<std::uint32_t>(count - it->second.min_level);
  }
  std::vector<Vec3> vetoed;
  build_levels(model, cfg.levels, remove_at, &vetoed);
  for (const Vec3& p : vetoed) {
    const BorderRef& r = seen.at({p.x, p.y});
    res.vetoes.push_back({r.border, r.index});
  }
  const std::string bytes = encode_tile(model);
  const fs::path rel = fs::path("tiles") / (key.name() + ".tnt");
  write_file_atomic(store / rel, bytes);
  res.entry = {key.col, key.row, rel.string(), crc32(bytes.data(), bytes.size()), bytes.size(), ""};
  res.seconds = t.seconds();
  return res;
}

// The tiles that share a border (one for a domain-edge border).
std::vector<TileKey> border_tiles(const TilingScheme& s, const BorderKey& b) {
  std::vector<TileKey> out;
  const TileKey t0 = b.axis == BorderAxis::vertical ? TileKey{b.col - 1, b.row} : TileKey{b.col, b.row - 1};
  const TileKey t1{b.col, b.row};
  for (const TileKey& t : {t0, t1})
    if (t.col >= 0 && t.row >= 0 && t.col < s.cols && t.row < s.rows) out.push_back(t);
  return out;
}

// Tiles through a bounded pipeline: at most threads + 1 tiles in memory. The sink is
// serial and in order, so results come in the order of `keys` whatever finishes first.
std::vector<TileResult> build_tiles(const JobConfig& cfg, const JobPlan& plan, const LakeLevels& lakes,
                                    const CutNetworks& cut, const std::vector<BorderData>& borders,
                                    const std::map<BorderKey, std::size_t>& border_index,
                                    const std::vector<TileKey>& keys, int threads, const fs::path& store,
                                    const std::function<void(const TileResult&)>& done) {
  std::vector<TileResult> results;
  std::size_t next = 0;
  tbb::parallel_pipeline(
      static_cast<std::size_t>(threads + 1),
      tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order,
                                          [&](tbb::flow_control& fc) -> std::size_t {
                                            if (next >= keys.size()) {
                                              fc.stop();
                                              return 0;
                                            }
                                            return next++;
                                          }) &
          tbb::make_filter<std::size_t, TileResult>(
              tbb::filter_mode::parallel,
              [&](std::size_t i) {
                const TileKey& k = keys[i];
                std::vector<const BorderData*> bs;
                std::vector<std::size_t> ids;
                for (const BorderKey& b : tile_borders(k)) {
                  ids.push_back(border_index.at(b));
                  bs.push_back(&borders[ids.back()]);
                }
                TileResult r = build_tile(cfg, plan, lakes, k, cut.tiles.at(k), bs, ids, store);
                spdlog::info("[tile {}] {} samples, {:.2f} s{}", k.name(), r.samples, r.seconds,
                             r.vetoes.empty() ? "" : fmt::format(", {} border vetoes", r.vetoes.size()));
                return r;
              }) &
          tbb::make_filter<TileResult, void>(tbb::filter_mode::serial_in_order,
                                             [&](TileResult r) {
                                               done(r);
                                               results.push_back(std::move(r));
                                             }));
  return results;
}

// Applies vetoes: each vetoed border point is kept at every level from now on (its
// border file is rewritten). Returns the tiles that share a changed border, in
// canonical order (row-major from the south-west), for the next round.
std::vector<TileKey> apply_vetoes(const JobPlan& plan, std::vector<BorderData>& borders,
                                  const std::vector<std::pair<std::size_t, std::size_t>>& vetoes,
                                  const fs::path& store) {
  std::set<std::size_t> changed;
  for (const auto& [b, i] : vetoes)
    if (b < borders.size() && i < borders[b].min_level.size() && borders[b].min_level[i] != 0) {
      borders[b].min_level[i] = 0;
      changed.insert(b);
    }
  std::set<std::pair<int, int>> tiles;  // (row, col)
  for (const std::size_t b : changed) {
    write_border(store / "borders" / (borders[b].name + ".tnb"), borders[b]);
    for (const TileKey& t : border_tiles(plan.scheme, plan.borders[b])) tiles.insert({t.row, t.col});
  }
  std::vector<TileKey> out;
  for (const auto& [r, c] : tiles) out.push_back({c, r});
  return out;
}

// What the shards of the latest split left: their tiles, the pre-pass summary and the
// border vetoes of their first round.
struct ShardParts {
  std::vector<ManifestTile> entries;
  nlohmann::json prepass;
  std::vector<std::pair<std::string, std::size_t>> vetoes;  // (border name, point index)
};

ShardParts read_shard_parts(const fs::path& store) {
  // The shard manifests of the latest split: every I of N must be there.
  int n = 0;
  for (const auto& f : fs::directory_iterator(store)) {
    int i = 0, c = 0;
    if (std::sscanf(f.path().filename().string().c_str(), "manifest.shard-%d-of-%d.json", &i, &c) == 2) n = std::max(n, c);
  }
  if (n == 0) throw RuntimeError(store.string() + ": no shard manifests (manifest.shard-I-of-N.json) to finalize");
  ShardParts out;
  for (int i = 1; i <= n; ++i) {
    const fs::path f = store / fmt::format("manifest.shard-{}-of-{}.json", i, n);
    if (!fs::exists(f))
      throw RuntimeError(fmt::format("{}: shard {}/{} has not finished (no {}); run it, then --finalize again",
                                     store.string(), i, n, f.filename().string()));
    const Manifest part = read_manifest_file(f);
    if (i == 1) out.prepass = part.summary;
    out.entries.insert(out.entries.end(), part.tiles.begin(), part.tiles.end());
    if (part.summary.contains("border_vetoes"))
      for (const auto& v : part.summary["border_vetoes"])
        out.vetoes.push_back({v.at(0).get<std::string>(), v.at(1).get<std::size_t>()});
  }
  out.prepass.erase("border_vetoes");
  std::sort(out.vetoes.begin(), out.vetoes.end());
  out.vetoes.erase(std::unique(out.vetoes.begin(), out.vetoes.end()), out.vetoes.end());
  return out;
}

}  // namespace

void write_outputs(const JobConfig& cfg, RunSummary* sum);

RunSummary run_tiled_job(const JobConfig& cfg, const JobPlan& plan, const TiledOptions& opt) {
  // --finalize: when no shard vetoed a border removal, the shards' tiles are final;
  // otherwise the pre-pass is run again here (it is deterministic) and the vetoed
  // rounds continue from the shards' tiles, exactly as in one whole run.
  std::optional<ShardParts> shards;
  if (opt.finalize_only) {
    shards = read_shard_parts(cfg.job.output);
    if (shards->vetoes.empty()) return finalize_shards(cfg, plan);
  }
  RunSummary sum;
  sum.store = cfg.job.output;
  sum.crs_name = plan.crs_name;
  sum.warnings = plan.warnings;
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(opt.threads));
  const fs::path store = cfg.job.output;
  Timer t;
  auto stage = [&](const std::string& name) {
    sum.stages.push_back({name, t.seconds(), peak_rss_bytes()});
    spdlog::info("{} done in {:.2f} s", name, t.seconds());
    t.reset();
  };

  // Network pre-pass: whole features, final heights.
  const fs::path base = cfg.file.parent_path();
  std::vector<NetworkData> nets;
  for (const auto& n : cfg.networks) {
    std::vector<std::string> w;
    nets.push_back({n, read_network(n, base, plan.wkt, plan.outline, cfg.rules.on_bad_feature, &w)});
    sum.warnings.insert(sum.warnings.end(), w.begin(), w.end());
  }
  ConstructionReport net_report;
  prepare_network_heights(nets, make_sampler(cfg, plan), cfg.rules, &net_report);
  sum.warnings.insert(sum.warnings.end(), net_report.warnings.begin(), net_report.warnings.end());
  const LakeLevels lakes(nets);
  CutNetworks cut = cut_networks(nets, plan.scheme);
  nets.clear();
  stage("networks");

  // Corners, then borders (each a pure function of its own data), in parallel.
  std::map<std::pair<int, int>, std::optional<Vec3>> corners;
  for (int r = 0; r <= plan.scheme.rows; ++r)
    for (int c = 0; c <= plan.scheme.cols; ++c) corners[{c, r}];
  std::vector<std::pair<int, int>> corner_keys;
  for (const auto& [k, v] : corners) corner_keys.push_back(k);
  std::vector<std::optional<Vec3>> corner_values(corner_keys.size());
  tbb::parallel_for(std::size_t{0}, corner_keys.size(), [&](std::size_t i) {
    const auto [c, r] = corner_keys[i];
    corner_values[i] = corner_vertex(cfg, plan, lakes, {plan.scheme.line_x(c), plan.scheme.line_y(r)});
  });
  for (std::size_t i = 0; i < corner_keys.size(); ++i) corners[corner_keys[i]] = corner_values[i];
  std::vector<BorderData> borders(plan.borders.size());
  fs::create_directories(store / "borders");
  fs::create_directories(store / "tiles");
  static const std::vector<BorderPoint> kNoPoints;
  tbb::parallel_for(std::size_t{0}, plan.borders.size(), [&](std::size_t i) {
    const auto it = cut.border_points.find(plan.borders[i]);
    borders[i] = build_border(cfg, plan, lakes, plan.borders[i], corners,
                              it == cut.border_points.end() ? kNoPoints : it->second);
    write_border(store / "borders" / (borders[i].name + ".tnb"), borders[i]);
  });
  std::map<BorderKey, std::size_t> border_index;
  for (std::size_t i = 0; i < plan.borders.size(); ++i) border_index[plan.borders[i]] = i;
  stage("borders");

  // Tiles, in rounds: a border point whose scheduled removal a tile cannot make within
  // the level's tolerance (a veto) is kept at every level from then on, and the tiles
  // sharing its border are built again, until no tile vetoes (each round only turns
  // scheduled points into kept ones, so this ends; usually after one round). A shard
  // runs the first round for its tiles and leaves the vetoes to --finalize.
  std::vector<TileKey> keys;
  for (const auto& tp : plan.tiles) keys.push_back(tp.key);
  const std::set<TileKey> planned(keys.begin(), keys.end());
  keys = select_shard(keys, opt.shard);
  std::map<TileKey, TileResult> built;
  std::vector<std::pair<std::size_t, std::size_t>> vetoes;
  std::vector<TileKey> todo = keys;
  // Progress: tiles done out of tiles to build (a round of vetoes adds its tiles).
  std::size_t tiles_total = 0, tiles_done = 0, cells_done = 0;
  Timer tiles_timer;
  auto tile_done = [&](const TileResult& r) {
    ++tiles_done;
    cells_done += r.samples;
    const double secs = std::max(tiles_timer.seconds(), 1e-9);
    const std::string msg = fmt::format("tiles {}/{}, {:.3g} cells/s", tiles_done, tiles_total, cells_done / secs);
    opt.progress(static_cast<double>(tiles_done) / std::max<std::size_t>(tiles_total, 1), msg.c_str());
  };
  if (shards) {
    for (const ManifestTile& e : shards->entries) {
      TileResult r;
      r.key = {e.col, e.row};
      r.entry = e;
      built[r.key] = r;
    }
    std::map<std::string, std::size_t> by_name;
    for (std::size_t i = 0; i < borders.size(); ++i) by_name[borders[i].name] = i;
    for (const auto& [name, i] : shards->vetoes) vetoes.push_back({by_name.at(name), i});
    todo.clear();
    for (const TileKey& t : apply_vetoes(plan, borders, vetoes, store))
      if (planned.count(t)) todo.push_back(t);
    sum.border_vetoes += vetoes.size();
    ++sum.border_rounds;
  }
  while (!todo.empty()) {
    vetoes.clear();
    tiles_total += todo.size();
    for (TileResult& r :
         build_tiles(cfg, plan, lakes, cut, borders, border_index, todo, opt.threads, store, tile_done)) {
      vetoes.insert(vetoes.end(), r.vetoes.begin(), r.vetoes.end());
      const TileKey k = r.key;
      built[k] = std::move(r);
    }
    if (vetoes.empty() || opt.shard.count > 1) break;
    todo.clear();
    for (const TileKey& t : apply_vetoes(plan, borders, vetoes, store))
      if (planned.count(t)) todo.push_back(t);
    sum.border_vetoes += vetoes.size();
    ++sum.border_rounds;
    spdlog::info("border vetoes: {} points kept, {} tiles to build again", vetoes.size(), todo.size());
  }
  std::vector<TileResult> results;
  for (auto& [k, r] : built) results.push_back(std::move(r));
  stage("tiles");

  std::vector<ManifestTile> entries;
  for (const auto& r : results)
    if (!r.entry.file.empty()) entries.push_back(r.entry);
  nlohmann::json prepass = {{"river_violations", net_report.river_violations},
                            {"river_fixed", net_report.river_fixed},
                            {"river_max_change", net_report.river_max_change},
                            {"warnings", sum.warnings}};
  if (opt.shard.count > 1 && !shards) {
    // A shard records what it built and its vetoes; `tnm run --finalize` writes the
    // manifest (building the vetoed tiles again first).
    nlohmann::json v = nlohmann::json::array();
    for (const auto& [b, i] : vetoes) v.push_back({borders[b].name, i});
    prepass["border_vetoes"] = v;
    Manifest part;
    part.job_name = cfg.job.name;
    part.crs_wkt = plan.wkt;
    part.crs_name = plan.crs_name;
    part.tiles = entries;
    part.summary = prepass;
    write_manifest_file(store / fmt::format("manifest.shard-{}-of-{}.json", opt.shard.index, opt.shard.count), part);
    stage("shard");
    return sum;
  }
  finalize_store(cfg, plan, entries, prepass, &sum);
  stage("finalize");
  write_outputs(cfg, &sum);
  stage("export");
  return sum;
}

void finalize_store(const JobConfig& cfg, const JobPlan& plan, std::vector<ManifestTile> entries,
                    const nlohmann::json& prepass, RunSummary* sum) {
  const fs::path store = cfg.job.output;
  std::sort(entries.begin(), entries.end(),
            [](const ManifestTile& a, const ManifestTile& b) { return std::pair{a.row, a.col} < std::pair{b.row, b.col}; });
  Manifest man;
  man.tnm_version = "0.1.0";
  man.job_name = cfg.job.name;
  man.crs_wkt = plan.wkt;
  man.crs_name = plan.crs_name;
  Hash64 h;
  h.add(config_to_yaml(cfg));
  man.config_hash = h.hex();
  for (const auto& n : cfg.networks) man.networks.push_back(n.name);
  const auto& s = plan.scheme;
  man.tiling = ManifestTiling{s.x0, s.y0, s.size_x, s.size_y, s.x_end, s.y_end, s.cols, s.rows};
  for (const BorderKey& b : plan.borders) {
    const fs::path rel = fs::path("borders") / (b.name() + ".tnb");
    const std::string bytes = read_file(store / rel);
    const BorderData bd = decode_border(bytes, (store / rel).string());
    man.borders.push_back({bd.name, rel.string(), crc32(bytes.data(), bytes.size()), bd.input_hash});
  }
  // Every figure is recomputed from the tile files, one tile in memory at a time, so a
  // run and a sharded run give the same manifest.
  std::uint64_t samples = 0, nodes = 0, links = 0, bridges = 0, snapped = 0;
  std::vector<double> sum2;
  std::vector<std::uint64_t> count;
  for (auto& e : entries) {
    const std::string bytes = read_file(store / e.file);
    if (crc32(bytes.data(), bytes.size()) != e.crc32 || bytes.size() != e.bytes)
      throw RuntimeError(fmt::format("{}: tile {} changed since it was written (checksum mismatch)",
                                     store.string(), e.file));
    const TNModel model = decode_tile(bytes, (store / e.file).string());
    samples += model.points.size();
    for (const auto& n : model.networks) {
      nodes += n.nodes.size();
      links += n.links.size();
    }
    bridges += model.bridges.size();
    snapped += model.report.samples_snapped;
    if (man.levels.size() < model.levels.size()) {
      man.levels.resize(model.levels.size());
      sum2.resize(model.levels.size());
      count.resize(model.levels.size());
    }
    for (std::size_t k = 0; k < model.levels.size(); ++k) {
      const Level& lv = model.levels[k];
      const VerticalError err = measure_vertical_error(lv.mesh, model.points, model.points.points());
      ManifestLevel& m = man.levels[k];
      m.level = static_cast<int>(k);
      m.tolerance = std::max(m.tolerance, lv.tolerance);
      m.horizontal = lv.horizontal;
      m.vertices += model.points.level_sizes().at(k);
      m.triangles += lv.mesh.num_triangles();
      for (const auto& c : lv.chains) m.link_vertices += c.vertices.size();
      m.max_error = std::max(m.max_error, err.max);
      sum2[k] += err.rmse * err.rmse * err.count;
      count[k] += err.count;
    }
  }
  for (std::size_t k = 0; k < man.levels.size(); ++k)
    man.levels[k].rmse = count[k] ? std::sqrt(sum2[k] / count[k]) : 0;
  man.tiles = std::move(entries);
  man.summary = prepass;
  man.summary["samples"] = samples;
  man.summary["cells"] = plan.total_samples;
  man.summary["nodes"] = nodes;
  man.summary["links"] = links;
  man.summary["bridges"] = bridges;
  man.summary["tiles"] = man.tiles.size();
  man.summary["samples_snapped"] = snapped;
  write_file_atomic(store / "config.yaml", config_to_yaml(cfg));
  write_manifest(store, man);
  if (sum) {
    sum->samples = samples;
    sum->cells = plan.total_samples;
    sum->nodes = nodes;
    sum->links = links;
    sum->bridges = bridges;
    sum->levels.clear();
    for (const auto& m : man.levels)
      sum->levels.push_back({m.level, m.tolerance, m.max_error, m.rmse, m.vertices, m.triangles, m.link_vertices});
  }
}

// The manifest's certified ε_k, level 0 (coarsest) first: the tileset's geometricError.
static std::vector<double> level_errors(const Manifest& m) {
  std::vector<double> e;
  for (const auto& l : m.levels) e.push_back(l.tolerance);
  return e;
}

// The config's outputs, each a merge of every tile of its level.
void write_outputs(const JobConfig& cfg, RunSummary* sum) {
  const Manifest m = read_manifest(cfg.job.output);
  std::vector<fs::path> tiles;
  for (const auto& t : m.tiles) tiles.push_back(cfg.job.output / t.file);
  for (const auto& out : cfg.outputs) {
    ExportOptions eo;
    eo.level = static_cast<std::size_t>(out.level.value_or(0));
    fs::path path = out.path.empty() ? cfg.job.output / "exports" /
                                           fmt::format("level{}.{}", eo.level, store_export_extension(out.format))
                                     : out.path;
    if (out.format == "tiles3d" && out.path.empty()) path = cfg.job.output / "exports" / "tiles3d";
    fs::create_directories(path.parent_path());
    if (out.format == "ply") export_ply(tiles, eo, path);
    else if (out.format == "obj") export_obj(tiles, eo, path);
    else if (out.format == "gpkg") export_gpkg(tiles, eo, path);
    else if (out.format == "glb") export_glb(tiles, eo, path);
    else if (out.format == "tiles3d") export_tiles3d(tiles, eo, level_errors(m), path);
    else if (out.format == "landxml" || out.format == "geojson" || out.format == "geotiff") {
      if (!export_store_output(cfg.job.output, out.format, eo.level, path)) continue;
    } else {
      spdlog::warn("outputs: format '{}' is not implemented yet; skipped", out.format);
      continue;
    }
    sum->exports.push_back(path);
  }
}

RunSummary finalize_shards(const JobConfig& cfg, const JobPlan& plan) {
  const fs::path store = cfg.job.output;
  RunSummary sum;
  sum.store = store;
  sum.crs_name = plan.crs_name;
  ShardParts parts = read_shard_parts(store);
  const std::vector<ManifestTile>& entries = parts.entries;
  const nlohmann::json& prepass = parts.prepass;
  finalize_store(cfg, plan, entries, prepass, &sum);
  sum.warnings = prepass.value("warnings", std::vector<std::string>{});
  write_outputs(cfg, &sum);
  return sum;
}

}  // namespace tnm
