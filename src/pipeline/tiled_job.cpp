#include "pipeline/tiled_job.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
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
#include "io/readers.hpp"
#include "model/checks.hpp"
#include "partition/border_profile.hpp"
#include "partition/cut_polyline.hpp"
#include "core/log.hpp"
#include "pipeline/feature_checks.hpp"
#include "pipeline/input_hash.hpp"
#include "pipeline/input_report.hpp"
#include "pipeline/resume.hpp"
#include "store/border_file.hpp"
#include "store/manifest.hpp"
#include "store/tile_file.hpp"

namespace tnm {
namespace fs = std::filesystem;
namespace {

bool is_outlier(const RulesSection& r, double z) { return r.outliers && !(z >= r.outlier_min_z && z <= r.outlier_max_z); }

std::string outlier_reason(const RulesSection& r) {
  return fmt::format("height outside rules.outliers [{}, {}]", r.outlier_min_z, r.outlier_max_z);
}

// Where a tile's window read reports the bad samples it skipped: only those the tile
// owns (half-open rule), so that a sample read by several windows is listed once.
struct SampleQa {
  TileKey tile;
  bool first_tile = false;  // reports the input-wide counts (points without position)
  InputReport* report = nullptr;
};

// Terrain samples in a window, over every terrain input (in config order), outliers
// (rules.outliers) removed, or fatal with on_bad_sample: fail. Every window applies the
// same rule, so tiles, borders and corners agree on the samples.
std::vector<Vec3> window_samples(const JobConfig& cfg, const JobPlan& plan, const Box2& window,
                                 const SampleQa* qa = nullptr) {
  std::vector<Vec3> out;
  const bool fail = cfg.rules.on_bad_sample == "fail";
  for (const auto& t : cfg.terrain) {
    TerrainSamples s = read_terrain_window(t, cfg.file.parent_path(), plan.wkt, window, cfg.rules.on_bad_sample);
    const std::string input = t.path.string();
    const auto owned = [&](Vec2 p) { return plan.scheme.tile_of(p.x, p.y) == qa->tile; };
    if (qa) {
      for (const SkippedSample& b : s.skipped)
        if (owned(b.at)) {
          ++qa->report->samples_read;
          qa->report->skip_sample(input,
                                  b.fault == SkippedSample::Fault::invalid_height
                                      ? "invalid height (NaN, infinite or null)"
                                      : "duplicate x,y with another height (the first is kept)",
                                  b.at, qa->tile);
        }
      if (qa->first_tile && s.unlocated_skipped > 0) {
        qa->report->samples_read += s.unlocated_skipped;
        qa->report->skip_sample(input, "no position (no geometry or invalid x,y)", std::nullopt, qa->tile,
                                s.unlocated_skipped);
      }
    }
    out.reserve(out.size() + s.points.size());
    for (const Vec3& p : s.points) {
      const bool mine = qa && owned(p.xy());
      if (mine) ++qa->report->samples_read;
      if (is_outlier(cfg.rules, p.z)) {
        if (fail)
          throw InputError(fmt::format("{}: height {} at ({}, {}) is outside rules.outliers [{}, {}] "
                                       "(on_bad_sample: fail)",
                                       input, p.z, p.x, p.y, cfg.rules.outlier_min_z, cfg.rules.outlier_max_z));
        if (mine) qa->report->skip_sample(input, outlier_reason(cfg.rules), p.xy(), qa->tile);
        continue;
      }
      out.push_back(p);
    }
  }
  return out;
}

// The terrain inputs, for messages: "a.tif" or "a.tif, b.csv".
std::string terrain_names(const JobConfig& cfg) {
  std::string s;
  for (const auto& t : cfg.terrain) s += (s.empty() ? "" : ", ") + t.path.string();
  return s;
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
      if (samples.size() < 3) {
        const Vec2 p = q[idx.front()];
        throw InputError(fmt::format("{}: no valid sample within {} m of ({}, {}), where a network height is to "
                                     "be sampled (is the terrain nodata there?)",
                                     terrain_names(cfg), margin(cfg, plan), p.x, p.y));
      }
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

// Everything a border is built from, read before it is built so that --resume can
// compare its hash with the border file's (input_hash.hpp says what the hash covers).
struct BorderInputs {
  std::vector<Vec3> samples;           // the strip's samples, lake interiors at their level
  std::optional<Vec3> ends[2];         // the corner vertices at its two ends
  std::string hash;
};

BorderInputs border_inputs(const JobConfig& cfg, const JobPlan& plan, const LakeLevels& lakes, const BorderKey& key,
                           const std::map<std::pair<int, int>, std::optional<Vec3>>& corners,
                           const std::vector<BorderPoint>& net_points, const std::string& config_hash) {
  BorderInputs in;
  const auto [a, b] = border_segment(plan.scheme, key);
  const bool vertical = key.axis == BorderAxis::vertical;
  Box2 strip{std::min(a.x, b.x), std::min(a.y, b.y), std::max(a.x, b.x), std::max(a.y, b.y)};
  strip = strip.inflated(margin(cfg, plan));
  in.samples = window_samples(cfg, plan, strip);
  for (auto& p : in.samples)
    if (const auto lv = lakes.level_at(p.xy())) p.z = *lv;
  const int c0 = key.col, r0 = key.row;
  const std::pair<int, int> ends[2] = {{c0, r0}, vertical ? std::pair{c0, r0 + 1} : std::pair{c0 + 1, r0}};
  for (int e = 0; e < 2; ++e)
    if (const auto it = corners.find(ends[e]); it != corners.end()) in.ends[e] = it->second;
  Hash64 h = start_input_hash("border", config_hash, plan.wkt);
  h.add(key.name());
  for (const Vec2 p : {a, b}) {
    h.add_double(p.x);
    h.add_double(p.y);
  }
  hash_points(h, in.samples);
  h.add_u64(net_points.size());
  for (const BorderPoint& p : net_points) {
    hash_points(h, std::span<const Vec3>(&p.p, 1));
    h.add_u64(p.flags);
  }
  for (const auto& e : in.ends) {
    h.add_u64(e ? 1 : 0);
    if (e) hash_points(h, std::span<const Vec3>(&*e, 1));
  }
  in.hash = h.hex();
  return in;
}

BorderData build_border(const JobConfig& cfg, const JobPlan& plan, const BorderKey& key, const BorderInputs& in,
                        const std::vector<BorderPoint>& net_points) {
  const auto [a, b] = border_segment(plan.scheme, key);
  const bool vertical = key.axis == BorderAxis::vertical;
  const std::vector<Vec3>& samples = in.samples;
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
  for (const auto& e : in.ends)
    if (e) pts.push_back({*e, static_cast<std::uint8_t>(kPointBorder | kPointCorner | kPointLocked)});
  auto along = [&](const BorderPoint& p) { return vertical ? p.p.y : p.p.x; };
  std::stable_sort(pts.begin(), pts.end(), [&](const BorderPoint& u, const BorderPoint& v) {
    if (along(u) != along(v)) return along(u) < along(v);
    return (u.flags & kPointLocked) > (v.flags & kPointLocked);
  });
  BorderData out;
  out.name = key.name();
  out.input_hash = in.hash;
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
  ManifestTile entry;             // file empty: the tile holds no data and has no file
  std::size_t samples = 0;
  double seconds = 0;
  enum class Status { built, reused, failed } status = Status::built;
  ExitCode error_code = ExitCode::ok;  // failed: the error's class and message
  std::string error;
  InputReport qa;                 // the bad samples this tile owns
};

// The tile's own terrain samples: those strictly inside its rectangle (the ones on a
// grid line are border points), lake interiors at their level (or dropped).
TerrainSamples tile_samples(const JobConfig& cfg, const JobPlan& plan, const LakeLevels& lakes, const TileKey& key,
                            const SampleQa* qa) {
  const Box2 box = plan.scheme.tile_box(key);
  TerrainSamples terrain;
  const double eps = snap_eps(plan);
  for (const Vec3& p : window_samples(cfg, plan, box, qa))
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
  return terrain;
}

// The tile's input hash (input_hash.hpp): everything build_tile reads.
std::string tile_input_hash(const std::string& config_hash, const JobPlan& plan, const TileKey& key,
                            const TerrainSamples& own, const std::vector<NetworkData>& nets,
                            const std::vector<const BorderData*>& borders) {
  Hash64 h = start_input_hash("tile", config_hash, plan.wkt);
  h.add(key.name());
  const Box2 box = plan.scheme.tile_box(key);
  for (const double v : {box.min_x, box.min_y, box.max_x, box.max_y}) h.add_double(v);
  hash_terrain(h, own);
  hash_networks(h, nets);
  h.add_u64(borders.size());
  for (const BorderData* b : borders) hash_border(h, *b);
  return h.hex();
}

TileResult build_tile(const JobConfig& cfg, const JobPlan& plan, const TileKey& key, TerrainSamples terrain,
                      const std::vector<NetworkData>& nets, const std::vector<const BorderData*>& borders,
                      const fs::path& store) {
  Timer t;
  const Box2 box = plan.scheme.tile_box(key);
  // Border points of the four borders; corners come twice (two borders) and once is kept.
  std::map<std::pair<double, double>, std::uint8_t> seen;
  for (const BorderData* b : borders)
    for (std::size_t i = 0; i < b->points.size(); ++i) {
      const Vec3& p = b->points[i];
      if (!seen.emplace(std::pair{p.x, p.y}, b->min_level[i]).second) continue;
      terrain.points.push_back(p);
      // Border points are locked (kept at every level) until the decimator removes the
      // ones a border's keep-set drops, identically in both tiles (issue 4 note).
      terrain.point_flags.push_back(static_cast<std::uint8_t>(b->flags[i] | kPointLocked));
    }
  TileResult res;
  res.samples = terrain.points.size();
  if (terrain.points.size() < 3) return res;  // a tile without data: nothing to write
  std::vector<Vec2> outline;
  terrain.domain = {{box.min_x, box.min_y}, {box.max_x, box.min_y}, {box.max_x, box.max_y}, {box.min_x, box.max_y}};
  TNModel model = build_finest_level(terrain, nets, cfg.rules, plan.wkt);
  terrain = TerrainSamples{};
  build_levels(model, cfg.levels);
  const std::string bytes = encode_tile(model);
  const fs::path rel = fs::path("tiles") / (key.name() + ".tnt");
  write_file_atomic(store / rel, bytes);
  res.entry = {key.col, key.row, rel.string(), crc32(bytes.data(), bytes.size()), bytes.size(), ""};
  res.seconds = t.seconds();
  return res;
}

// With --resume: the border file if it holds this border built from the same inputs.
bool reuse_border(const fs::path& file, const std::string& name, const std::string& hash, BorderData* out) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return false;
  try {
    BorderData b = read_border(file);
    if (b.name != name || b.input_hash != hash) return false;
    *out = std::move(b);
    return true;
  } catch (const Error& e) {
    spdlog::debug("rebuilding: {}", e.what());
    return false;
  }
}

// One tile of the pipeline: its inputs read and hashed; reused when --resume finds it
// unchanged, else built, written and recorded. Errors fail this tile only.
TileResult run_tile(const JobConfig& cfg, const JobPlan& plan, const LakeLevels& lakes, const TileKey& k,
                    bool first_tile, const std::vector<NetworkData>& nets,
                    const std::vector<const BorderData*>& borders, const std::string& config_hash,
                    const ResumeState& resume, const fs::path& store) {
  TileResult r;
  try {
    Timer t;
    InputReport qa;
    const SampleQa sq{k, first_tile, &qa};
    TerrainSamples own = tile_samples(cfg, plan, lakes, k, &sq);
    const std::string hash = tile_input_hash(config_hash, plan, k, own, nets, borders);
    if (const auto prev = resume.reusable(k, hash)) {
      r.entry = *prev;
      r.status = TileResult::Status::reused;
      r.samples = own.points.size();
      spdlog::info("unchanged (input hash {}), kept {}", hash, prev->file.empty() ? "(no data)" : prev->file);
    } else {
      r = build_tile(cfg, plan, k, std::move(own), nets, borders, store);
      r.entry.col = k.col;
      r.entry.row = k.row;
      r.entry.input_hash = hash;
      resume.record(r.entry);
      spdlog::info("{} samples, {:.2f} s{}", r.samples, t.seconds(), r.entry.file.empty() ? " (no data)" : "");
    }
    r.qa = std::move(qa);
  } catch (const Error& e) {
    r.status = TileResult::Status::failed;
    r.error_code = e.code();
    r.error = e.what();
  } catch (const std::exception& e) {
    r.status = TileResult::Status::failed;
    r.error_code = ExitCode::runtime_failure;
    r.error = e.what();
  }
  if (r.status == TileResult::Status::failed) spdlog::error("failed: {}", r.error);
  r.entry.col = k.col;
  r.entry.row = k.row;
  return r;
}

}  // namespace

void write_outputs(const JobConfig& cfg, RunSummary* sum);

RunSummary run_tiled_job(const JobConfig& cfg, const JobPlan& plan, const TiledOptions& opt) {
  if (opt.finalize_only) return finalize_shards(cfg, plan);
  RunSummary sum;
  sum.store = cfg.job.output;
  sum.crs_name = plan.crs_name;
  sum.warnings = plan.warnings;
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(opt.threads));
  const fs::path store = cfg.job.output;
  const std::string config_hash = tile_config_hash(cfg);
  Timer t;
  auto stage = [&](const std::string& name) {
    sum.stages.push_back({name, t.seconds(), peak_rss_bytes()});
    spdlog::info("{} done in {:.2f} s", name, t.seconds());
    t.reset();
  };

  // Network pre-pass: whole features, checked, final heights.
  const fs::path base = cfg.file.parent_path();
  InputReport qa;
  std::vector<NetworkData> nets;
  for (const auto& n : cfg.networks) {
    std::vector<std::string> w;
    nets.push_back({n, read_network(n, base, plan.wkt, plan.outline, cfg.rules.on_bad_feature, &w)});
    check_network_features(nets.back(), cfg.rules, &w);
    sum.warnings.insert(sum.warnings.end(), w.begin(), w.end());
  }
  qa.features = skipped_features(nets);
  ConstructionReport net_report;
  prepare_network_heights(nets, make_sampler(cfg, plan), cfg.rules, &net_report);
  sum.warnings.insert(sum.warnings.end(), net_report.warnings.begin(), net_report.warnings.end());
  const LakeLevels lakes(nets);
  CutNetworks cut = cut_networks(nets, plan.scheme);
  nets.clear();
  stage("networks");

  ensure_directory(store / "borders");
  ensure_directory(store / "tiles");
  ensure_directory(store / "progress");
  // A killed run's temporary files (never read) go; with shards, other processes may
  // be writing theirs on another machine, so only a whole run cleans up.
  if (opt.shard.count == 1)
    if (const std::size_t n = remove_stale_temporaries(store)) spdlog::info("removed {} stale temporary file(s)", n);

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
  std::vector<char> border_reused(plan.borders.size(), 0);
  static const std::vector<BorderPoint> kNoPoints;
  tbb::parallel_for(std::size_t{0}, plan.borders.size(), [&](std::size_t i) {
    const LogScope scope("border " + plan.borders[i].name());
    const auto it = cut.border_points.find(plan.borders[i]);
    const auto& net_points = it == cut.border_points.end() ? kNoPoints : it->second;
    const BorderInputs in = border_inputs(cfg, plan, lakes, plan.borders[i], corners, net_points, config_hash);
    const fs::path file = store / "borders" / (plan.borders[i].name() + ".tnb");
    if (opt.resume && reuse_border(file, plan.borders[i].name(), in.hash, &borders[i])) {
      border_reused[i] = 1;
      return;
    }
    borders[i] = build_border(cfg, plan, plan.borders[i], in, net_points);
    write_border(file, borders[i]);
  });
  std::map<BorderKey, std::size_t> border_index;
  for (std::size_t i = 0; i < plan.borders.size(); ++i) border_index[plan.borders[i]] = i;
  sum.borders_reused = static_cast<std::size_t>(std::count(border_reused.begin(), border_reused.end(), 1));
  sum.borders_built = plan.borders.size() - sum.borders_reused;
  stage("borders");

  // Tiles through a bounded pipeline: at most threads + 1 tiles in memory. The sink is
  // serial and in order so the manifest lists tiles in canonical order whatever
  // finishes first. A tile that fails is reported and the others go on.
  std::vector<TileKey> keys;
  for (const auto& tp : plan.tiles) keys.push_back(tp.key);
  const TileKey first_tile = keys.front();
  keys = select_shard(keys, opt.shard);
  const ResumeState resume(store, opt.resume);
  std::vector<TileResult> results;
  std::size_t next = 0;
  tbb::parallel_pipeline(
      static_cast<std::size_t>(opt.threads + 1),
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
                const LogScope scope("tile " + k.name());
                std::vector<const BorderData*> bs;
                for (const BorderKey& b : tile_borders(k)) bs.push_back(&borders[border_index.at(b)]);
                return run_tile(cfg, plan, lakes, k, k == first_tile, cut.tiles.at(k), bs, config_hash, resume,
                                store);
              }) &
          tbb::make_filter<TileResult, void>(tbb::filter_mode::serial_in_order, [&](TileResult r) {
            qa.merge_samples(r.qa);
            r.qa = InputReport{};
            results.push_back(std::move(r));
          }));
  stage("tiles");

  std::vector<ManifestTile> entries;
  const TileResult* first_failure = nullptr;
  for (const auto& r : results) {
    if (r.status == TileResult::Status::failed) {
      ++sum.tiles_failed;
      if (!first_failure) first_failure = &r;
      continue;
    }
    if (r.entry.file.empty()) ++sum.tiles_empty;
    else if (r.status == TileResult::Status::reused) ++sum.tiles_reused;
    else ++sum.tiles_built;
    if (!r.entry.file.empty()) entries.push_back(r.entry);
  }
  if (opt.shard.count == 1 && !first_failure && sum.tiles_empty == results.size())
    throw InputError(fmt::format("{}: no valid sample in the domain (all nodata{})", terrain_names(cfg),
                                 qa.samples_skipped.empty() ? "" : ", or every sample skipped as bad"));
  sum.samples_skipped = qa.skipped_count() - qa.features.size();
  sum.features_skipped = qa.features.size();
  if (first_failure) {
    // manifest.json is left as it was (the last finished run); the tiles built are kept
    // with their progress records, so --resume redoes only the failed ones.
    throw Error(first_failure->error_code,
                fmt::format("{} of {} tile(s) failed (first: tile {}: {}); {} tile(s) built or unchanged are kept: "
                            "fix the cause and run again with --resume",
                            sum.tiles_failed, results.size(), TileKey{first_failure->entry.col,
                                                                       first_failure->entry.row}.name(),
                            first_failure->error, results.size() - sum.tiles_failed));
  }
  nlohmann::json prepass = {{"river_violations", net_report.river_violations},
                            {"river_fixed", net_report.river_fixed},
                            {"river_max_change", net_report.river_max_change},
                            {"warnings", sum.warnings}};
  if (opt.shard.count > 1) {
    // A shard records what it built; `tnm run --finalize` writes the manifest.
    Manifest part;
    part.tnm_version = kTnmVersion;
    part.job_name = cfg.job.name;
    part.crs_wkt = plan.wkt;
    part.crs_name = plan.crs_name;
    part.tiles = entries;
    part.summary = prepass;
    part.summary["qa_input"] = to_json(qa);
    write_manifest_file(store / fmt::format("manifest.shard-{}-of-{}.json", opt.shard.index, opt.shard.count), part);
    stage("shard");
    return sum;
  }
  finalize_store(cfg, plan, entries, prepass, qa, &sum);
  stage("finalize");
  write_outputs(cfg, &sum);
  stage("export");
  return sum;
}

namespace {

// Tile and border files the manifest does not list: left by an earlier run with another
// tiling, or a tile that has no data any more. Removed so that the store holds exactly
// what its manifest says (and equals a fresh run's).
void remove_unlisted_files(const fs::path& store, const Manifest& man) {
  std::set<std::string> listed;
  for (const auto& t : man.tiles) listed.insert(fs::path(t.file).lexically_normal().string());
  for (const auto& b : man.borders) listed.insert(fs::path(b.file).lexically_normal().string());
  for (const char* dir : {"tiles", "borders"}) {
    std::error_code ec;
    if (!fs::is_directory(store / dir, ec)) continue;
    for (const auto& f : fs::directory_iterator(store / dir, ec)) {
      const std::string ext = f.path().extension().string();
      if (ext != ".tnt" && ext != ".tnb") continue;
      const std::string rel = (fs::path(dir) / f.path().filename()).lexically_normal().string();
      if (listed.count(rel)) continue;
      std::error_code rm;
      if (fs::remove(f.path(), rm)) spdlog::info("removed {} (not part of this job any more)", rel);
    }
  }
}

}  // namespace

void finalize_store(const JobConfig& cfg, const JobPlan& plan, std::vector<ManifestTile> entries,
                    const nlohmann::json& prepass, const InputReport& qa, RunSummary* sum) {
  const fs::path store = cfg.job.output;
  std::sort(entries.begin(), entries.end(),
            [](const ManifestTile& a, const ManifestTile& b) { return std::pair{a.row, a.col} < std::pair{b.row, b.col}; });
  Manifest man;
  man.tnm_version = kTnmVersion;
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
  write_input_report(store, qa);
  write_file_atomic(store / "config.yaml", config_to_yaml(cfg));
  write_manifest(store, man);  // the commit point: the store is now this run's
  remove_unlisted_files(store, man);
  ResumeState(store, false).clear();
  remove_stale_temporaries(store);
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

// The config's outputs, each a merge of every tile of its level.
void write_outputs(const JobConfig& cfg, RunSummary* sum) {
  const Manifest m = read_manifest(cfg.job.output);
  std::vector<fs::path> tiles;
  for (const auto& t : m.tiles) tiles.push_back(cfg.job.output / t.file);
  for (const auto& out : cfg.outputs) {
    ExportOptions eo;
    eo.level = static_cast<std::size_t>(out.level.value_or(0));
    const fs::path path = out.path.empty()
                              ? cfg.job.output / "exports" / fmt::format("level{}.{}", eo.level, out.format)
                              : out.path;
    fs::create_directories(path.parent_path());
    if (out.format == "ply") export_ply(tiles, eo, path);
    else if (out.format == "obj") export_obj(tiles, eo, path);
    else if (out.format == "gpkg") export_gpkg(tiles, eo, path);
    else {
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
  // The shard manifests of the latest split: every I of N must be there.
  int n = 0;
  for (const auto& f : fs::directory_iterator(store)) {
    int i = 0, c = 0;
    if (std::sscanf(f.path().filename().string().c_str(), "manifest.shard-%d-of-%d.json", &i, &c) == 2) n = std::max(n, c);
  }
  if (n == 0) throw RuntimeError(store.string() + ": no shard manifests (manifest.shard-I-of-N.json) to finalize");
  std::vector<ManifestTile> entries;
  nlohmann::json prepass;
  InputReport qa;
  for (int i = 1; i <= n; ++i) {
    const fs::path f = store / fmt::format("manifest.shard-{}-of-{}.json", i, n);
    if (!fs::exists(f))
      throw RuntimeError(fmt::format("{}: shard {}/{} has not finished (no {}); run it, then --finalize again",
                                     store.string(), i, n, f.filename().string()));
    const Manifest part = read_manifest_file(f);
    if (i == 1) prepass = part.summary;
    const InputReport part_qa = input_report_from_json(part.summary.value("qa_input", nlohmann::json()));
    if (i == 1) qa.features = part_qa.features;  // every shard read the same features
    qa.merge_samples(part_qa);
    entries.insert(entries.end(), part.tiles.begin(), part.tiles.end());
  }
  prepass.erase("qa_input");
  finalize_store(cfg, plan, entries, prepass, qa, &sum);
  sum.warnings = prepass.value("warnings", std::vector<std::string>{});
  write_outputs(cfg, &sum);
  return sum;
}

}  // namespace tnm
