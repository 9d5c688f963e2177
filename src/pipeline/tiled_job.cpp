#include "pipeline/tiled_job.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <span>
#include <tuple>
#include <unordered_map>

#include "config/config_to_yaml.hpp"
#include "construct/build_finest_level.hpp"
#include "construct/orient.hpp"
#include "construct/sample_heights.hpp"
#include "construct/tile_support.hpp"
#include "construct/topology.hpp"
#include "core/checksum.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/timer.hpp"
#include "decimate/build_levels.hpp"
#include "export/exporters.hpp"
#include "export/store_export.hpp"
#include "io/readers.hpp"
#include "partition/border_profile.hpp"
#include "partition/cut_polyline.hpp"
#include "pipeline/feature_checks.hpp"
#include "pipeline/input_hash.hpp"
#include "pipeline/input_report.hpp"
#include "pipeline/resume.hpp"
#include "store/background_sync.hpp"
#include "store/border_file.hpp"
#include "store/checkpoint_file.hpp"
#include "store/manifest.hpp"
#include "store/tile_file.hpp"

namespace tnm {
namespace fs = std::filesystem;
namespace {

bool is_outlier(const RulesSection& r, double z) {
  return r.outliers && !(z >= r.outlier_min_z && z <= r.outlier_max_z);
}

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

// Terrain samples in windows, over every terrain input (in config order), outliers
// (rules.outliers) removed, or fatal with on_bad_sample: fail. Every window applies the
// same rule, so tiles, borders and corners agree on the samples. Each input is opened
// on its first read and kept open for the next windows (one reader per thread).
class WindowReader {
 public:
  WindowReader(const JobConfig& cfg, const JobPlan& plan)
      : cfg_(cfg), plan_(plan), inputs_(cfg.terrain.size()) {}
  // With one raster input, *grid (if given) receives the window's post grid
  // (TerrainSamples grid fields, post_index into the returned points, kNone for a post
  // that is nodata or removed); otherwise grid->grid_cols is 0.
  std::vector<Vec3> read(const Box2& window, const SampleQa* qa = nullptr, TerrainSamples* grid = nullptr);

 private:
  const JobConfig& cfg_;
  const JobPlan& plan_;
  std::vector<std::unique_ptr<TerrainWindowReader>> inputs_;
};

std::vector<Vec3> WindowReader::read(const Box2& window, const SampleQa* qa, TerrainSamples* grid) {
  const JobConfig& cfg = cfg_;
  const JobPlan& plan = plan_;
  std::vector<Vec3> out;
  const bool fail = cfg.rules.on_bad_sample == "fail";
  if (grid) *grid = TerrainSamples{};
  for (std::size_t ti = 0; ti < cfg.terrain.size(); ++ti) {
    const TerrainInput& t = cfg.terrain[ti];
    if (!inputs_[ti])
      inputs_[ti] =
          std::make_unique<TerrainWindowReader>(t, cfg.file.parent_path(), plan.wkt, cfg.rules.on_bad_sample);
    TerrainSamples s = inputs_[ti]->read(window);
    // index of s.points[i] in out (kNone: removed), for the post grid
    std::vector<std::uint32_t> kept;
    const bool keep_grid = grid && cfg.terrain.size() == 1 && s.grid_cols > 0 && s.grid_rows > 0;
    if (keep_grid) kept.assign(s.points.size(), kNone);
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
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      const Vec3& p = s.points[i];
      const bool mine = qa && owned(p.xy());
      if (mine) ++qa->report->samples_read;
      if (is_outlier(cfg.rules, p.z)) {
        if (fail)
          throw InputError(
              fmt::format("{}: height {} at ({}, {}) is outside rules.outliers [{}, {}] "
                          "(on_bad_sample: fail)",
                          input, p.z, p.x, p.y, cfg.rules.outlier_min_z, cfg.rules.outlier_max_z));
        if (mine) qa->report->skip_sample(input, outlier_reason(cfg.rules), p.xy(), qa->tile);
        continue;
      }
      if (keep_grid) kept[i] = static_cast<std::uint32_t>(out.size());
      out.push_back(p);
    }
    if (keep_grid) {
      grid->grid_col0 = s.grid_col0;
      grid->grid_row0 = s.grid_row0;
      grid->grid_cols = s.grid_cols;
      grid->grid_rows = s.grid_rows;
      grid->post_index = std::move(s.post_index);
      for (std::uint32_t& i : grid->post_index)
        if (i != kNone) i = i < kept.size() ? kept[i] : kNone;
    }
  }
  return out;
}

// One WindowReader a thread, opened on first use, for a phase that reads many windows
// (opening the inputs and setting up their transformations takes about 1.2 ms a reader).
class ThreadReaders {
 public:
  ThreadReaders(const JobConfig& cfg, const JobPlan& plan) : cfg_(cfg), plan_(plan) {}
  WindowReader& local() {
    std::optional<WindowReader>& r = readers_.local();
    if (!r) r.emplace(cfg_, plan_);
    return *r;
  }
  void clear() { readers_.clear(); }  // closes their inputs

 private:
  const JobConfig& cfg_;
  const JobPlan& plan_;
  tbb::enumerable_thread_specific<std::optional<WindowReader>> readers_;
};

// Whether the environment variable `name` is `value` (the TNM_TEST_* switches).
bool env_is(const char* name, const char* value) {
  const char* e = std::getenv(name);
  return e && std::string(e) == value;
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

// Posts on a side of the sampler's blocks: a block's window holds about (256 + 2 x
// margin)^2 samples, however large the tiles are.
constexpr double kSamplerBlockPosts = 256;

// Heights at query points, for the network pre-pass. The queries of a tile are grouped
// into square blocks of kSamplerBlockPosts posts from the tile's south-west corner, and
// each block is answered from the samples around its queries plus a margin; an answer
// certified there is the one of all samples, whatever the window (sample_heights'
// window mode). The rest (in nodata holes wider than the margin, outside the samples'
// hull, in sparse data) are answered from the tile's window plus a margin, as they were
// before blocks. The grouping and the windows depend on the plan and the queries only,
// so the answers are deterministic. Blocks keep the pre-pass memory small: a 4M-cell
// tile's whole window held about 300 MB, and its freed heap did not fit the tile's
// arrays after it (a 1-tile job's peak went from 665 to 568 MiB). Blocks are answered in
// parallel, each thread with its inputs opened once; an error is reported for the first
// tile (in tile order) that has one, whatever the thread count.
HeightSampler make_sampler(const JobConfig& cfg, const JobPlan& plan) {
  return [&cfg, &plan](std::span<const Vec2> q) {
    std::vector<double> z(q.size(), std::nan(""));
    const double side = kSamplerBlockPosts * plan.post_spacing;
    using Blocks = std::map<std::pair<std::int64_t, std::int64_t>, std::vector<std::size_t>>;
    std::map<TileKey, Blocks> by_tile;
    for (std::size_t i = 0; i < q.size(); ++i) {
      const TileKey key = plan.scheme.tile_of(q[i].x, q[i].y);
      const Box2 box = plan.scheme.tile_box(key);
      const auto block = [&](double d) {
        return side > 0 && std::isfinite(d / side) ? static_cast<std::int64_t>(std::floor(d / side)) : 0;
      };
      by_tile[key][{block(q[i].y - box.min_y), block(q[i].x - box.min_x)}].push_back(i);
    }
    const std::vector<std::pair<TileKey, Blocks>> groups(by_tile.begin(), by_tile.end());
    // The blocks in (tile, block) order, answered in parallel: a tile's blocks are as
    // many tasks, so a tile with many queries does not hold one thread alone. Each
    // thread opens the inputs once.
    struct Block {
      std::size_t group;
      const std::vector<std::size_t>* idx;
      std::vector<std::size_t> rest;  // not certified in the block
      std::exception_ptr error;
    };
    std::vector<Block> blocks;
    for (std::size_t g = 0; g < groups.size(); ++g)
      for (const auto& entry : groups[g].second) blocks.push_back({g, &entry.second, {}, nullptr});
    ThreadReaders readers(cfg, plan);
    tbb::parallel_for(std::size_t{0}, blocks.size(), [&](std::size_t b) {
      Block& blk = blocks[b];
      try {
        WindowReader& reader = readers.local();
        Box2 win;
        for (std::size_t i : *blk.idx) win.expand(q[i].x, q[i].y);
        win = win.inflated(margin(cfg, plan));
        const auto samples = reader.read(win);
        std::vector<Vec2> qq;
        for (std::size_t i : *blk.idx) qq.push_back(q[i]);
        std::vector<std::uint8_t> certified;
        const auto h = sample_heights(samples, qq, true, &win, &certified);
        for (std::size_t j = 0; j < blk.idx->size(); ++j)
          if (certified[j])
            z[(*blk.idx)[j]] = h[j];
          else
            blk.rest.push_back((*blk.idx)[j]);
      } catch (...) {
        blk.error = std::current_exception();
      }
    });
    // Then per tile the queries its blocks left, in block order, from the tile's window;
    // an error is the first block's of the tile that has one, else the tile's own.
    std::vector<std::exception_ptr> errors(groups.size());
    std::vector<std::vector<std::size_t>> rest(groups.size());
    for (Block& blk : blocks) {
      if (blk.error && !errors[blk.group]) errors[blk.group] = blk.error;
      rest[blk.group].insert(rest[blk.group].end(), blk.rest.begin(), blk.rest.end());
    }
    tbb::parallel_for(std::size_t{0}, groups.size(), [&](std::size_t g) {
      if (errors[g] || rest[g].empty()) return;
      try {
        WindowReader& reader = readers.local();
        Box2 win = plan.scheme.tile_box(groups[g].first);
        for (std::size_t i : rest[g]) win.expand(q[i].x, q[i].y);
        const auto samples = reader.read(win.inflated(margin(cfg, plan)));
        if (samples.size() < 3) {
          const Vec2 p = q[rest[g].front()];
          throw InputError(
              fmt::format("{}: no valid sample within {} m of ({}, {}), where a network height is to "
                          "be sampled (is the terrain nodata there?)",
                          terrain_names(cfg), margin(cfg, plan), p.x, p.y));
        }
        std::vector<Vec2> qq;
        for (std::size_t i : rest[g]) qq.push_back(q[i]);
        const auto h = sample_heights(samples, qq);
        for (std::size_t j = 0; j < rest[g].size(); ++j) z[rest[g][j]] = h[j];
      } catch (...) {
        errors[g] = std::current_exception();
      }
    });
    for (const std::exception_ptr& e : errors)
      if (e) std::rethrow_exception(e);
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

// A network's point on a border, and a network's segment lying along a border.
struct NetOnBorder {
  Vec3 p;
  std::uint32_t network;
};
struct NetAlongBorder {
  Vec3 a, b;  // a before b along the border
  std::uint32_t network;
};

// What the networks give a border: the points it must carry (heights resolved), and the
// network segments lying along it (its terrain points on them give way, build_border).
struct BorderNetworks {
  std::vector<BorderPoint> points;
  std::vector<NetAlongBorder> along;
};

// Networks cut into per-tile pieces, and what they give each border.
struct CutNetworks {
  std::map<TileKey, std::vector<NetworkData>> tiles;
  std::map<BorderKey, BorderNetworks> borders;
  // The resolved height of every network point on a grid line, by position (x, y).
  std::map<std::pair<double, double>, double> heights;
};

// A border's network segments lying along it (a before b, sorted by a), for the
// networks through a position of the border and their heights there.
class AlongBorder {
 public:
  AlongBorder(std::vector<NetAlongBorder> along, bool vertical)
      : along_(std::move(along)), vertical_(vertical) {
    for (NetAlongBorder& g : along_)
      if (at(g.b) < at(g.a)) std::swap(g.a, g.b);
    std::stable_sort(along_.begin(), along_.end(),
                     [&](const NetAlongBorder& u, const NetAlongBorder& v) { return at(u.a) < at(v.a); });
    max_end_.resize(along_.size());
    for (std::size_t k = 0; k < along_.size(); ++k)
      max_end_[k] = std::max(k ? max_end_[k - 1] : -HUGE_VAL, at(along_[k].b));
  }
  double at(const Vec3& p) const { return vertical_ ? p.y : p.x; }
  // Appends (network, its z at s: linear by length) for every network with a segment
  // strictly through position s that `present` does not hold yet.
  void add_networks_at(double s, std::vector<std::pair<std::uint32_t, double>>& present) const {
    auto k = static_cast<std::size_t>(
        std::lower_bound(along_.begin(), along_.end(), s,
                         [&](const NetAlongBorder& g, double v) { return at(g.a) < v; }) -
        along_.begin());
    while (k-- > 0 && max_end_[k] > s) {
      const NetAlongBorder& g = along_[k];
      if (at(g.b) <= s ||
          std::any_of(present.begin(), present.end(), [&](const auto& x) { return x.first == g.network; }))
        continue;
      const double t = (s - at(g.a)) / (at(g.b) - at(g.a));
      present.push_back({g.network, g.a.z + t * (g.b.z - g.a.z)});
    }
  }
  const std::vector<NetAlongBorder>& segments() const { return along_; }
  std::vector<NetAlongBorder> take() { return std::move(along_); }

 private:
  std::vector<NetAlongBorder> along_;
  std::vector<double> max_end_;  // max_end_[k]: the furthest end of along_[0..k]
  bool vertical_;
};

// Of the networks at a point ((network, its z) pairs, at least one), the z that
// height_network picks; classes[n] is network n's class.
double picked_height(std::vector<std::pair<std::uint32_t, double>>& present,
                     std::span<const NetworkClass> classes, const RulesSection& rules) {
  if (present.size() == 1) return present[0].second;
  std::sort(present.begin(), present.end());
  std::vector<NetworkClass> here;
  for (const auto& x : present) here.push_back(classes[x.first]);
  return present[height_network(here, rules)].second;
}

// The heights of a border's network points as the tiles' topology gives their vertices
// (construct/topology.hpp, height_network): where networks meet at a point (their own
// points there, or a segment of one lying along the border through it), the point takes
// the height of the network the rule picks, e.g. the river's where a road crosses a
// river that runs along the border. Each network's z there is its own point's, or its
// segment's linear interpolation by length.
BorderNetworks resolve_border_heights(const BorderKey& key, std::vector<NetOnBorder> pts,
                                      std::vector<NetAlongBorder> along,
                                      std::span<const NetworkClass> classes, const RulesSection& rules) {
  AlongBorder index(std::move(along), key.axis == BorderAxis::vertical);
  auto at = [&](const Vec3& p) { return index.at(p); };
  std::stable_sort(pts.begin(), pts.end(), [&](const NetOnBorder& u, const NetOnBorder& v) {
    return std::tuple(at(u.p), u.network) < std::tuple(at(v.p), v.network);
  });
  BorderNetworks out;
  out.points.reserve(pts.size());
  std::vector<std::pair<std::uint32_t, double>> present;  // (network, its z here)
  for (std::size_t i = 0; i < pts.size();) {
    std::size_t j = i;
    while (j < pts.size() && pts[j].p.xy() == pts[i].p.xy()) ++j;
    present.clear();
    for (std::size_t k = i; k < j; ++k)  // own points: the first of each network
      if (present.empty() || present.back().first != pts[k].network)
        present.push_back({pts[k].network, pts[k].p.z});
    index.add_networks_at(at(pts[i].p), present);
    const double z = picked_height(present, classes, rules);
    for (std::size_t k = i; k < j; ++k) {
      Vec3 p = pts[k].p;
      p.z = z;
      out.points.push_back({p, static_cast<std::uint8_t>(kPointBorder | kPointLocked)});
    }
    i = j;
  }
  out.along = index.take();
  return out;
}

// Network points within eps of an interior grid line are moved onto it (both lines near
// a corner: onto the corner). A point a rounding away from a line (two rivers crossing
// at a tile corner: their junction came 1 ulp east of it) otherwise made cut points and
// pieces within ulps of each other, and the tiles on either side disagreed about the
// vertex there (a border mismatch, a crack). A move is at most eps (1e-9 of a tile).
void snap_to_grid_lines(std::vector<NetworkData>& nets, const TilingScheme& s, double eps) {
  const auto snap = [&](double v, double origin, double size, int lines, auto line) {
    const double k = std::round((v - origin) / size);
    if (k < 1 || k >= lines) return v;  // the domain's edge lines are not borders
    const double at = line(static_cast<int>(k));
    return std::abs(v - at) <= eps ? at : v;
  };
  for (NetworkData& nd : nets)
    for (Feature& f : nd.layer.features)
      for (FeaturePart& part : f.parts) {
        bool moved = false;
        for (Vec3& p : part.points) {
          const Vec2 was = p.xy();
          p.x = snap(p.x, s.x0, s.size_x, s.cols, [&](int c) { return s.line_x(c); });
          p.y = snap(p.y, s.y0, s.size_y, s.rows, [&](int r) { return s.line_y(r); });
          moved |= p.xy() != was;
        }
        if (moved)  // two points a rounding apart may now be one
          part.points.erase(std::unique(part.points.begin(), part.points.end(),
                                        [](const Vec3& a, const Vec3& b) { return a.xy() == b.xy(); }),
                            part.points.end());
      }
}

CutNetworks cut_networks(const std::vector<NetworkData>& nets, const TilingScheme& s, const LakeLevels& lakes,
                         const RulesSection& rules) {
  CutNetworks out;
  std::map<BorderKey, std::vector<NetOnBorder>> on_border;
  std::map<BorderKey, std::vector<NetAlongBorder>> along_border;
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
          std::vector<Vec3> pts = pc.points;
          // A cut point inside a lake takes the lake's level, as the pre-pass gave the
          // network's own vertices there (flatten_vertices_in_lakes: rivers, and sampled
          // heights of the other classes): the cut interpolated between the vertices
          // either side of the lake, below or above its level.
          const ZSource zs = nets[ni].input.z;
          if (nets[ni].input.cls == NetworkClass::river ||
              (nets[ni].input.cls != NetworkClass::lake && zs == ZSource::sample))
            for (Vec3& p : pts)
              if (!borders_of_point(s, p.xy()).empty())
                if (const auto lv = lakes.level_at(p.xy())) p.z = *lv;
          FeaturePart fp;
          fp.points = pts;
          fp.closed = pc.closed || (pieces.size() == 1 && part.closed);
          fp.clipped_start = pc.starts_at_border || (pi == 0 && part.clipped_start);
          fp.clipped_end = pc.ends_at_border || (pi + 1 == pieces.size() && part.clipped_end);
          layer.features.back().parts.push_back(std::move(fp));
          // Network points on grid lines are locked border points of every border they
          // touch; a segment between two points of one border lies along it.
          std::vector<BorderKey> prev, here;
          for (std::size_t i = 0; i <= pts.size(); ++i) {
            const bool wrap = i == pts.size();
            if (wrap && !(pc.closed && pts.size() > 2)) break;
            const Vec3& p = pts[wrap ? 0 : i];
            here = borders_of_point(s, p.xy());
            if (!wrap)
              for (const BorderKey& b : here) on_border[b].push_back({p, static_cast<std::uint32_t>(ni)});
            if (i > 0)
              for (const BorderKey& b : here)
                if (std::find(prev.begin(), prev.end(), b) != prev.end())
                  along_border[b].push_back({pts[i - 1], p, static_cast<std::uint32_t>(ni)});
            std::swap(prev, here);
          }
        }
      }
  std::vector<NetworkClass> classes;
  for (const NetworkData& n : nets) classes.push_back(n.input.cls);
  for (auto& [b, pts] : on_border) {
    auto it = along_border.find(b);
    out.borders[b] = resolve_border_heights(
        b, std::move(pts), it == along_border.end() ? std::vector<NetAlongBorder>{} : std::move(it->second),
        classes, rules);
  }
  // The pieces' own points on the grid lines take the resolved heights too: a tile
  // interpolates a network's z between its piece's points, and a piece end that kept its
  // cut height (e.g. a river leaving a lake across a shore that lies on the border) would
  // bend the river between its border vertex and the next. Every border a point lies on
  // resolves it alike (its own points go to each of them; a segment along a border
  // passes through no corner).
  for (const auto& [b, bn] : out.borders)
    for (const BorderPoint& p : bn.points) out.heights.emplace(std::pair{p.p.x, p.p.y}, p.p.z);
  for (auto& [k, tile_nets] : out.tiles)
    for (NetworkData& n : tile_nets)
      for (Feature& f : n.layer.features)
        for (FeaturePart& part : f.parts)
          for (Vec3& p : part.points)
            if (const auto it = out.heights.find({p.x, p.y}); it != out.heights.end()) p.z = it->second;
  return out;
}

// The corner vertex at a grid corner inside the data: z interpolated from the samples
// around it (lake level inside a lake). Returns nullopt outside the data.
std::optional<Vec3> corner_vertex(const JobConfig& cfg, const JobPlan& plan, const LakeLevels& lakes,
                                  WindowReader& reader, Vec2 c) {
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
  const auto samples = reader.read(Box2{c.x, c.y, c.x, c.y}.inflated(m));
  if (samples.size() < 3) return std::nullopt;
  const Vec2 q[1] = {c};
  double z = sample_heights(samples, q)[0];
  if (const auto lv = lakes.level_at(c)) z = *lv;
  return Vec3{c.x, c.y, z};
}

// Everything a border is built from, read before it is built so that --resume can
// compare its hash with the border file's (input_hash.hpp says what the hash covers).
struct BorderInputs {
  std::vector<Vec3> samples;    // the strip's samples, lake interiors at their level
  std::optional<Vec3> ends[2];  // the corner vertices at its two ends
  std::string hash;
};

BorderInputs border_inputs(const JobConfig& cfg, const JobPlan& plan, const LakeLevels& lakes,
                           WindowReader& reader, const BorderKey& key,
                           const std::map<std::pair<int, int>, std::optional<Vec3>>& corners,
                           const BorderNetworks& nets, const std::string& config_hash) {
  BorderInputs in;
  const auto [a, b] = border_segment(plan.scheme, key);
  const bool vertical = key.axis == BorderAxis::vertical;
  Box2 strip{std::min(a.x, b.x), std::min(a.y, b.y), std::max(a.x, b.x), std::max(a.y, b.y)};
  strip = strip.inflated(margin(cfg, plan));
  in.samples = reader.read(strip);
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
  h.add_u64(nets.points.size());
  for (const BorderPoint& p : nets.points) {
    hash_points(h, std::span<const Vec3>(&p.p, 1));
    h.add_u64(p.flags);
  }
  h.add_u64(nets.along.size());
  for (const NetAlongBorder& g : nets.along) {
    hash_points(h, std::span<const Vec3>(&g.a, 1));
    hash_points(h, std::span<const Vec3>(&g.b, 1));
    h.add_u64(g.network);
  }
  for (const auto& e : in.ends) {
    h.add_u64(e ? 1 : 0);
    if (e) hash_points(h, std::span<const Vec3>(&*e, 1));
  }
  in.hash = h.hex();
  return in;
}

// Drops the plain crossing points (flags kPointBorder alone: where the border line
// crosses an edge of the strip's samples) that lie within kMinGapFraction median gaps
// of the point before them, or of a network or corner point after them. Across a post
// grid that is not aligned with the tiles (a geographic DEM in a projected CRS) the line
// crosses cell edges and diagonals at any spacing, down to millimetres; a vertex that
// close to the next makes triangles too thin for the decimator's shape bound, so both
// tiles veto its removal level after level. The surface along the border then
// interpolates over the dropped point (no input post lies on a border line).
// The median gap between consecutive positions (ascending; at least 3 of them).
double median_gap(std::span<const double> s) {
  std::vector<double> gaps(s.size() - 1);
  for (std::size_t i = 0; i + 1 < s.size(); ++i) gaps[i] = s[i + 1] - s[i];
  std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
  return gaps[gaps.size() / 2];
}

void drop_close_crossings(BorderData& b, bool vertical) {
  constexpr double kMinGapFraction = 0.1;
  const std::size_t n = b.points.size();
  if (n < 3) return;
  auto along = [&](const Vec3& p) { return vertical ? p.y : p.x; };
  std::vector<double> s(n);
  for (std::size_t i = 0; i < n; ++i) s[i] = along(b.points[i]);
  const double min_gap = kMinGapFraction * median_gap(s);
  auto plain = [&](std::size_t i) { return b.flags[i] == kPointBorder && i != 0 && i + 1 != n; };
  std::vector<Vec3> points;
  std::vector<std::uint8_t> flags;
  for (std::size_t i = 0; i < n; ++i) {
    if (!points.empty() && s[i] - along(points.back()) < min_gap) {
      if (plain(i)) continue;  // too close to the point before it
      // A network or corner point right after a plain one (not the first point).
      if (points.size() > 1 && flags.back() == kPointBorder) {
        points.pop_back();
        flags.pop_back();
      }
    }
    points.push_back(b.points[i]);
    flags.push_back(b.flags[i]);
  }
  b.points = std::move(points);
  b.flags = std::move(flags);
}

// A border's terrain points (flags kPointBorder alone, not its ends) give way to its
// networks as a tile's samples do (construct/snap.hpp, topology.hpp): one closer than
// rules.snap to a network point on the border or on a network segment lying along it is
// dropped; with snap 0 one on such a segment is a vertex of the network and takes the
// network's height there (height_network among the segments through it). The tiles
// cannot do this themselves: a border point is fixed, never snapped.
void give_way_to_networks(BorderData& b, bool vertical, const BorderNetworks& nets, const JobConfig& cfg) {
  const std::size_t n = b.points.size();
  if (n < 3 || (nets.along.empty() && (nets.points.empty() || cfg.rules.snap <= 0))) return;
  const AlongBorder index(nets.along, vertical);
  std::vector<double> net_s;
  for (const BorderPoint& p : nets.points) net_s.push_back(index.at(p.p));
  std::sort(net_s.begin(), net_s.end());
  std::vector<NetworkClass> classes;
  for (const NetworkInput& ni : cfg.networks) classes.push_back(ni.cls);
  std::vector<std::pair<std::uint32_t, double>> on;  // (network, its z) of segments through a point
  std::vector<Vec3> points;
  std::vector<std::uint8_t> flags;
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 p = b.points[i];
    if (b.flags[i] == kPointBorder && i != 0 && i + 1 != n) {
      const double s = index.at(p);
      on.clear();
      index.add_networks_at(s, on);
      double d = on.empty() ? HUGE_VAL : 0.0;
      const auto it = std::lower_bound(net_s.begin(), net_s.end(), s);
      if (it != net_s.end()) d = std::min(d, *it - s);
      if (it != net_s.begin()) d = std::min(d, s - *(it - 1));
      if (d < cfg.rules.snap) continue;
      if (!on.empty()) p.z = picked_height(on, classes, cfg.rules);
    }
    points.push_back(p);
    flags.push_back(b.flags[i]);
  }
  b.points = std::move(points);
  b.flags = std::move(flags);
}

BorderData build_border(const JobConfig& cfg, const JobPlan& plan, const LakeLevels& lakes,
                        const BorderKey& key, const BorderInputs& in, const BorderNetworks& nets) {
  const auto [a, b] = border_segment(plan.scheme, key);
  const bool vertical = key.axis == BorderAxis::vertical;
  const std::vector<Vec3>& samples = in.samples;
  std::vector<BorderPoint> pts;
  const double len = vertical ? b.y - a.y : b.x - a.x;
  const double eps = 1e-9 * std::max(len, 1.0);
  for (Vec3 p : line_vertices(samples, a, b, snap_eps(plan))) {
    const double s = vertical ? p.y - a.y : p.x - a.x;
    if (s <= eps || s >= len - eps) continue;  // the ends are the corners'
    // The strip's samples in a lake are at its level, but a crossing of an edge from
    // one of them to a sample outside interpolates between the level and the ground:
    // inside the lake the border is at the level, as the tile's own points are.
    if (const auto lv = lakes.level_at(p.xy())) p.z = *lv;
    pts.push_back({p, kPointBorder});
  }
  for (const auto& np : nets.points) pts.push_back(np);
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
  give_way_to_networks(out, vertical, nets, cfg);
  drop_close_crossings(out, vertical);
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
  // The first level's chords stay within kFirstChordGaps median gaps: a tile removes
  // those border vertices beside untouched rows of posts, and every triangle it makes
  // must have 2 area >= 1e-3 (longest edge)^2 (the decimator's shape bound), which
  // fails for chords longer than about 31 gaps of posts as far from the border.
  constexpr double kFirstChordGaps = 30;
  const double max_first_chord =
      s.size() > 2 ? kFirstChordGaps * median_gap(s) : std::numeric_limits<double>::infinity();
  // The coarser levels' keep-sets are decimated at 3/4 of their tolerance. The profile
  // alone does not say whether a tile can remove a point within eps_k: the rows of
  // samples beside the border may be rougher. A removal the tile cannot make is a veto,
  // and a veto builds the tiles of that border again. Measured on three jobs (the 4.2M
  // bench job, Jacksboro in 5 km tiles, the demo), 3/4 halves the vetoes for 0.6 to 2.5 %
  // more triangles at those levels, and the jobs run 8 to 11 % faster at one thread.
  // The first level keeps its full tolerance: there the factor saved few vetoes and
  // cost triangles.
  constexpr double kCoarseProfileShare = 0.75;
  std::vector<double> profile_tolerances = cfg.levels.tolerances;
  for (std::size_t k = 1; k < profile_tolerances.size(); ++k)
    profile_tolerances[k] = std::max(profile_tolerances[k - 1], kCoarseProfileShare * profile_tolerances[k]);
  // Samples beside the line, for the first level's chords (decimate_profile's near):
  // twice the decimator's shape bound, as the chord's triangle may be longer than it.
  // TNM_TEST_NO_NEAR_SAMPLES=1 leaves them out (tests that need more vetoes).
  constexpr double kSliver = 2e-3;
  std::vector<NearSample> near;
  if (std::isfinite(max_first_chord) && !env_is("TNM_TEST_NO_NEAR_SAMPLES", "1")) {
    const double reach = kSliver * max_first_chord;
    for (const Vec3& p : samples) {
      const double d = vertical ? std::abs(p.x - a.x) : std::abs(p.y - a.y);
      if (d > snap_eps(plan) && d < reach) near.push_back({vertical ? p.y : p.x, d});
    }
    std::sort(near.begin(), near.end(),
              [](const NearSample& u, const NearSample& v) { return u.s != v.s ? u.s < v.s : u.d < v.d; });
  }
  out.min_level = decimate_profile(s, z, locked, profile_tolerances, max_first_chord, near, kSliver);
  if (!out.points.empty())
    spdlog::debug("border {}: {} points, from ({}, {}) to ({}, {})", out.name, out.points.size(),
                  out.points.front().x, out.points.front().y, out.points.back().x, out.points.back().y);
  return out;
}

struct TileResult {
  TileKey key;
  ManifestTile entry;  // file empty: the tile holds no data and has no file
  std::size_t samples = 0;
  double seconds = 0;
  bool first_level_resumed = false;  // its first level came from its checkpoint
  // Border points (border index in plan.borders, point index) whose scheduled removal
  // could not be made within the level's tolerance in this tile.
  std::vector<std::pair<std::size_t, std::size_t>> vetoes;
  // How this evaluation went (resume.hpp): built now, its file reused, or only its
  // vetoes known from an earlier evaluation (the file is built at the end if needed).
  enum class Status { built, reused, vetoes_known, failed } status = Status::built;
  std::string input_hash;
  std::optional<Hash64> input_prefix;  // tile_input_prefix, for an evaluation that keeps this build
  std::string content_hash;            // of the tile file (resume.hpp TileRecord)
  ExitCode error_code = ExitCode::ok;  // failed: the error's class and message
  std::string error;
  InputReport qa;  // the bad samples this tile owns (first round only)
};

// The tile's own terrain samples: those strictly inside its rectangle (the ones on a
// grid line are border points), lake interiors at their level (or dropped).
TerrainSamples tile_samples(const JobConfig& cfg, const JobPlan& plan, const LakeLevels& lakes,
                            WindowReader& reader, const TileKey& key, const SampleQa* qa) {
  const Box2 box = plan.scheme.tile_box(key);
  TerrainSamples terrain;
  const double eps = snap_eps(plan);
  // The raster's post grid goes along (post_index into the tile's own points), so that
  // construction splits the plain cells directly instead of inserting every post into
  // CGAL; cells with a post that is not the tile's own (on or beyond the tile border,
  // dropped in a lake) are left to CGAL with the border points.
  TerrainSamples grid;
  const std::vector<Vec3> window = reader.read(box, qa, &grid);
  // Room for the border points build_tile appends and the network vertices that
  // construction adds, so that neither grows (copies) the samples again.
  terrain.points.reserve(window.size() + window.size() / 16 + 4096);
  terrain.point_flags.reserve(window.size() + window.size() / 16 + 4096);
  std::vector<std::uint32_t> own(window.size(), kNone);
  for (std::size_t i = 0; i < window.size(); ++i) {
    const Vec3& p = window[i];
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
      own[i] = static_cast<std::uint32_t>(terrain.points.size());
      terrain.points.push_back(q);
      terrain.point_flags.push_back(flags);
    }
  }
  if (grid.grid_cols > 0) {
    terrain.grid_col0 = grid.grid_col0;
    terrain.grid_row0 = grid.grid_row0;
    terrain.grid_cols = grid.grid_cols;
    terrain.grid_rows = grid.grid_rows;
    terrain.post_index = std::move(grid.post_index);
    for (std::uint32_t& i : terrain.post_index)
      if (i != kNone) i = own[i];
  }
  return terrain;
}

// The tile's input hash (input_hash.hpp): everything build_tile reads. The part before
// the borders (its samples and network pieces, the same in every round) and the whole.
Hash64 tile_input_prefix(const std::string& config_hash, const JobPlan& plan, const TileKey& key,
                         const TerrainSamples& own, const std::vector<NetworkData>& nets) {
  Hash64 h = start_input_hash("tile", config_hash, plan.wkt);
  h.add(key.name());
  const Box2 box = plan.scheme.tile_box(key);
  for (const double v : {box.min_x, box.min_y, box.max_x, box.max_y}) h.add_double(v);
  hash_terrain(h, own);
  hash_networks(h, nets);
  return h;
}

std::string tile_input_hash(Hash64 prefix, const std::vector<const BorderData*>& borders) {
  prefix.add_u64(borders.size());
  for (const BorderData* b : borders) hash_border(prefix, *b);
  return prefix.hex();
}

// A tile's construction kept for its next evaluation (evaluate_first_rounds): the
// finest level as build_finest_level made it, before decimation. Only the borders'
// keep-sets differ between rounds, and construction reads them only as the kPointLocked
// flag it carries (min_level 0), which rounds only add; so the model with the new
// flags is what constructing again gives.
struct Construction {
  TileKey key;
  TNModel model;
  std::size_t samples = 0;  // TileResult::samples
  Hash64 prefix;            // tile_input_prefix
  // Each border's min_level as this model was built (tile_borders order).
  std::vector<std::vector<std::uint8_t>> min_levels;
};

// A kept construction's bytes per sample (a point and its flags 25, the finest mesh 54:
// two triangles of three 9-byte half-edges, the post lattice 4, and room for the
// networks and vector slack; a 262k-cell tile's peak grew by 16-26 MB), and how many may
// exist at once: the plan's peak estimate (job_plan.hpp) allows threads + 1 tiles of
// kBytesPerSample, and the copies stay within that one extra tile.
constexpr std::uint64_t kKeptBytesPerSample = 96;
constexpr std::size_t kMaxKept = kBytesPerSample / kKeptBytesPerSample;

fs::path checkpoint_path(const fs::path& store, const TileKey& key) {
  return store / "checkpoints" / (key.name() + ".tnc");
}

// Builds the tile from its own samples, its network pieces and its borders (their
// keep-sets imposed), writes tiles/C_R.tnt (or *file) and reports the border vetoes.
TileResult build_tile(const JobConfig& cfg, const JobPlan& plan, const LakeLevels& lakes, const TileKey& key,
                      TerrainSamples terrain, const std::vector<NetworkData>& nets,
                      const std::vector<const BorderData*>& borders,
                      const std::vector<std::size_t>& border_ids, const fs::path& store,
                      const fs::path* file = nullptr, Construction* reuse = nullptr,
                      std::optional<Construction>* keep = nullptr) {
  Timer t;
  const Box2 box = plan.scheme.tile_box(key);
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
      if (reuse) continue;
      terrain.points.push_back(p);
      std::uint8_t flags = b->flags[i];
      if (b->min_level[i] == 0) flags |= kPointLocked;
      terrain.point_flags.push_back(flags);
    }
  }
  TileResult res;
  res.key = key;
  TNModel model;
  if (reuse) {
    res.samples = reuse->samples;
    model = std::move(reuse->model);
    for (std::size_t v = 0; v < model.points.size(); ++v) {
      const auto id = static_cast<VertexId>(v);
      if (!(model.points.flags(id) & kPointBorder)) continue;
      const Vec3& p = model.points.points()[v];
      if (const auto it = seen.find({p.x, p.y}); it != seen.end() && it->second.min_level == 0)
        model.points.add_flags(id, kPointLocked);
    }
  } else {
    res.samples = terrain.points.size();
    // A tile without data: nothing to write. So is one whose points all lie on a line:
    // only the points of a border it shares with a tile that has data (a sliver of the
    // tiling beyond the curved edge of a geographic DEM's footprint).
    if (all_collinear(terrain.points)) return res;
    terrain.domain = {
        {box.min_x, box.min_y}, {box.max_x, box.min_y}, {box.max_x, box.max_y}, {box.min_x, box.max_y}};
    model = build_finest_level(std::move(terrain), nets, cfg.rules, plan.wkt, &lakes);
    terrain = TerrainSamples{};
    if (keep) {
      *keep = Construction{key, model, res.samples, {}, {}};
      for (const BorderData* b : borders) (*keep)->min_levels.push_back(b->min_level);
    }
  }
  const double construct_s = t.seconds();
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
  // The first level's checkpoint: a later round that builds this tile again (a
  // neighbour vetoed a removal at a coarser level) starts from it (docs/tiling.md).
  // TNM_TEST_NO_CHECKPOINT=1 builds every level (the test that both give one store).
  const fs::path ckpt_file = checkpoint_path(store, key);
  const bool use_ckpt = count >= 2 && !env_is("TNM_TEST_NO_CHECKPOINT", "1");
  LevelCheckpoint ckpt;
  if (use_ckpt)
    if (auto c = read_checkpoint(ckpt_file)) ckpt = std::move(*c);
  std::vector<Vec3> vetoed;
  build_levels(model, cfg.levels, remove_at, &vetoed, use_ckpt ? &ckpt : nullptr);
  const double levels_s = t.seconds();
  res.first_level_resumed = use_ckpt && ckpt.resumed;
  if (use_ckpt && !ckpt.resumed && ckpt.key != 0) {
    try {  // a cache: without it a later round builds the tile in full
      fs::create_directories(ckpt_file.parent_path());
      write_checkpoint(ckpt_file, ckpt);
    } catch (const std::exception& e) {
      spdlog::warn("first-level checkpoint not written ({}): a later round builds the tile in full", e.what());
    }
  }
  ckpt = LevelCheckpoint{};
  const double checkpoint_s = t.seconds();
  std::set<std::pair<double, double>> vetoed_xy;
  for (const Vec3& p : vetoed) {
    const BorderRef& r = seen.at({p.x, p.y});
    res.vetoes.push_back({r.border, r.index});
    vetoed_xy.insert({p.x, p.y});
  }
  // A vetoed point was kept at every level, as the next round's keep-sets say: its flag
  // says so too, so that this file is byte for byte what the next round would build
  // from those keep-sets (the tile then keeps this build, see adoptable_tiles).
  if (!vetoed_xy.empty())
    for (std::size_t v = 0; v < model.points.size(); ++v) {
      const Vec3& p = model.points.points()[v];
      if ((model.points.flags(static_cast<VertexId>(v)) & kPointBorder) && vetoed_xy.count({p.x, p.y}))
        model.points.add_flags(static_cast<VertexId>(v), kPointLocked);
    }
  // Streamed to the file (the model freed as it goes): a tile and its bytes are never
  // both in memory.
  const fs::path rel = fs::path("tiles") / (key.name() + ".tnt");
  const WrittenFile written = write_tile(file ? *file : store / rel, std::move(model), Durability::deferred);
  res.entry = {key.col, key.row, rel.string(), written.crc32, written.bytes, ""};
  res.content_hash = written.content_hash;
  res.seconds = t.seconds();
  spdlog::debug("built in {:.3f} s: construct {:.3f}{}, levels {:.3f}, checkpoint {:.3f}, write {:.3f}",
                res.seconds, construct_s, reuse ? " (kept from its last build)" : "", levels_s - construct_s,
                checkpoint_s - levels_s, res.seconds - checkpoint_s);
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

// Whether a border file exists and was built from inputs with this hash (--resume:
// the border is then unchanged; its keep-set may still gain vetoes in the rounds).
bool same_border_inputs(const fs::path& file, const std::string& hash) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return false;
  try {
    return read_border(file).input_hash == hash;
  } catch (const Error& e) {
    spdlog::debug("{}", e.what());
    return false;
  }
}

// What one tile round needs besides the tile keys.
struct RoundContext {
  const JobConfig& cfg;
  const JobPlan& plan;
  const LakeLevels& lakes;
  const CutNetworks& cut;
  const std::vector<BorderData>& borders;
  const std::map<BorderKey, std::size_t>& border_index;
  const std::string& config_hash;
  const fs::path& store;
  const ResumeState& resume;
  // This run's evaluations of each tile before this round (resume.hpp TileRecord).
  const std::map<TileKey, std::vector<TileEvaluation>>& history;
  TileKey first_tile;  // reports the input-wide sample counts
  int threads = 1;
  BackgroundSync* syncer = nullptr;  // takes each tile file written
  ThreadReaders* readers = nullptr;  // for the tiles' samples
  WindowReader& reader() const { return readers->local(); }
};

BorderVetoes veto_names(const RoundContext& c, const std::vector<std::pair<std::size_t, std::size_t>>& v) {
  BorderVetoes out;
  for (const auto& [b, i] : v) out.push_back({c.borders[b].name, i});
  return out;
}

std::vector<std::pair<std::size_t, std::size_t>> veto_indices(const RoundContext& c, const BorderVetoes& v) {
  std::map<std::string, std::size_t> by_name;
  for (std::size_t i = 0; i < c.borders.size(); ++i) by_name[c.borders[i].name] = i;
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (const auto& [name, i] : v)
    if (const auto it = by_name.find(name); it != by_name.end()) out.push_back({it->second, i});
  return out;
}

// A tile's evaluations for its record: this run's so far, `now`, then what earlier runs
// knew (resume.hpp TileRecord).
std::vector<TileEvaluation> tile_rounds(const RoundContext& c, const TileKey& k, const TileEvaluation* now) {
  std::vector<TileEvaluation> out;
  if (const auto it = c.history.find(k); it != c.history.end()) out = it->second;
  if (now) out.push_back(*now);
  if (const TileRecord* old = c.resume.find(k))
    for (const TileEvaluation& e : old->rounds)
      if (std::none_of(out.begin(), out.end(),
                       [&](const TileEvaluation& x) { return x.input_hash == e.input_hash; }))
        out.push_back(e);
  return out;
}

// A tile's inputs: its borders (c.borders', or `copy` of them in tile_borders order),
// its own samples and its network pieces, and their hash.
struct TileInputs {
  std::vector<std::size_t> ids;  // the tile's borders' indices in c.borders
  std::vector<const BorderData*> borders;
  TerrainSamples own;  // empty when a kept construction stands for them
  Hash64 prefix;       // tile_input_prefix
  std::string hash;
};

bool can_reuse(const Construction& kept, const TileKey& k, const std::vector<const BorderData*>& borders);

// With a construction kept from this tile's last build that can stand for these borders
// (*kept; anything else there is dropped) the samples are not read again: the hash
// before the borders is the kept one.
// So does `prefix`, the hash of the samples and networks from an earlier evaluation, for
// one that keeps its build and reads no samples.
TileInputs read_tile_inputs(const RoundContext& c, const TileKey& k, const SampleQa* sq,
                            const std::vector<BorderData>* copy = nullptr,
                            std::optional<Construction>* kept = nullptr, const Hash64* prefix = nullptr) {
  Timer t;
  TileInputs in;
  for (const BorderKey& b : tile_borders(k)) in.ids.push_back(c.border_index.at(b));
  for (std::size_t j = 0; j < in.ids.size(); ++j)
    in.borders.push_back(copy ? &(*copy)[j] : &c.borders[in.ids[j]]);
  if (kept && *kept && !can_reuse(**kept, k, in.borders)) kept->reset();
  if (kept && *kept) {
    in.prefix = (*kept)->prefix;
  } else if (prefix) {
    in.prefix = *prefix;
  } else {
    in.own = tile_samples(c.cfg, c.plan, c.lakes, c.reader(), k, sq);
    in.prefix = tile_input_prefix(c.config_hash, c.plan, k, in.own, c.cut.tiles.at(k));
  }
  const double read_s = t.seconds();
  in.hash = tile_input_hash(in.prefix, in.borders);
  spdlog::debug("samples read in {:.3f} s, input hashed in {:.3f} s", read_s, t.seconds() - read_s);
  return in;
}

// Whether a kept construction can stand for a build from these borders: the same tile,
// and every point its borders kept at every level then (locked) still kept.
bool can_reuse(const Construction& kept, const TileKey& k, const std::vector<const BorderData*>& borders) {
  if (!(kept.key == k) || kept.min_levels.size() != borders.size()) return false;
  for (std::size_t j = 0; j < borders.size(); ++j) {
    const std::vector<std::uint8_t>& then = kept.min_levels[j];
    const std::vector<std::uint8_t>& now = borders[j]->min_level;
    if (then.size() != now.size()) return false;
    for (std::size_t i = 0; i < now.size(); ++i)
      if (then[i] == 0 && now[i] != 0) return false;
  }
  return true;
}

// A build's record: first without a file entry (the file is about to change), then,
// once it is in place, with the new one. The evaluations are tile_rounds'.
void record_building(const RoundContext& c, const TileKey& k) {
  c.resume.record(k, TileRecord{ManifestTile{k.col, k.row, "", 0, 0, ""}, tile_rounds(c, k, nullptr), ""});
}

void record_built(const RoundContext& c, const TileKey& k, const TileResult& r, const std::string& hash) {
  const TileEvaluation now{hash, veto_names(c, r.vetoes)};
  c.resume.record(k, TileRecord{r.entry, tile_rounds(c, k, &now), r.content_hash});
}

// One tile of a round: its inputs read and hashed; then (resume.hpp) its file reused,
// or its vetoes taken from an earlier evaluation (build_anyway = false), or built,
// written and recorded. Errors fail this tile only.
//
// kept (optional): a construction kept from this tile's last build, used if it can stand
// for this one (can_reuse), else dropped; with keep, this build's construction is left
// there (for a second round about to follow on the same thread).
TileResult evaluate_tile(const RoundContext& c, const TileKey& k, bool first_round, bool build_anyway,
                         const TileResult* adopt, std::optional<Construction>* kept = nullptr,
                         bool keep = false) {
  const LogScope scope("tile " + k.name());
  TileResult r;
  std::optional<Construction> made;  // this build's, to keep
  try {
    Timer t;
    InputReport qa;
    const SampleQa sq{k, k == c.first_tile, &qa};
    const Hash64* prefix = adopt && adopt->input_prefix ? &*adopt->input_prefix : nullptr;
    TileInputs in = read_tile_inputs(c, k, first_round ? &sq : nullptr, nullptr, kept, prefix);
    Construction* reuse = kept && *kept ? &**kept : nullptr;
    // The tile's samples (with its border points), read or not.
    const std::size_t samples = reuse ? reuse->samples : prefix ? adopt->samples : in.own.points.size();
    const std::string& hash = in.hash;
    TerrainSamples& own = in.own;
    const auto known = c.resume.known_vetoes(k, hash);
    std::string file_hash;
    if (const auto prev = known ? c.resume.reusable(k, hash, &file_hash) : std::nullopt) {
      r.content_hash = file_hash;
      r.entry = *prev;
      r.status = TileResult::Status::reused;
      r.samples = samples;
      r.vetoes = veto_indices(c, *known);
      spdlog::info("unchanged (input hash {}), kept {}", hash, prev->file.empty() ? "(no data)" : prev->file);
    } else if (adopt) {
      // Only this tile's own vetoes changed its borders: building again from the new
      // keep-sets gives its last file, byte for byte, and no veto (adoptable_tiles).
      r = *adopt;
      r.vetoes.clear();
      r.entry.input_hash = hash;
      std::vector<TileEvaluation> rounds;
      if (const auto it = c.history.find(k); it != c.history.end()) rounds = it->second;
      rounds.push_back({hash, {}});
      c.resume.record(k, TileRecord{r.entry, rounds, r.content_hash});
      spdlog::info("keeps its build: the border changes are its own vetoes");
    } else if (known && !build_anyway) {
      r.status = TileResult::Status::vetoes_known;
      r.samples = samples;
      r.vetoes = veto_indices(c, *known);
      spdlog::debug("input hash {} seen before: its {} veto(es) reused, built if it stays", hash,
                    known->size());
    } else {
      record_building(c, k);
      r = build_tile(c.cfg, c.plan, c.lakes, k, std::move(own), c.cut.tiles.at(k), in.borders, in.ids,
                     c.store, nullptr, reuse, keep && kept ? &made : nullptr);
      if (made) made->prefix = in.prefix;
      if (c.syncer && !r.entry.file.empty()) c.syncer->add(c.store / r.entry.file);
      r.entry.col = k.col;
      r.entry.row = k.row;
      r.entry.input_hash = hash;
      record_built(c, k, r, hash);
      spdlog::info("{} samples, {:.2f} s{}{}{}", r.samples, t.seconds(),
                   r.entry.file.empty() ? " (no data)" : "",
                   r.first_level_resumed ? ", first level from its checkpoint" : "",
                   r.vetoes.empty() ? "" : fmt::format(", {} border vetoes", r.vetoes.size()));
    }
    r.input_hash = hash;
    r.input_prefix = in.prefix;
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
  if (r.status == TileResult::Status::failed) {
    spdlog::error("failed: {}", r.error);
    made.reset();
  }
  // What was kept is used or of no use any more; this build's construction replaces it.
  if (kept) *kept = std::move(made);
  r.key = k;
  r.entry.col = k.col;
  r.entry.row = k.row;
  return r;
}

// A second-round tile built ahead (evaluate_first_rounds): from a copy of its borders
// as they are while some are still open, into `file` (not its tile file, and not
// recorded). It stands for the tile's evaluation if its borders end as copied: the
// inputs are then the same, and so are the file and the vetoes.
TileResult build_ahead(const RoundContext& c, const TileKey& k, const std::vector<BorderData>& copy,
                       const fs::path& file, std::optional<Construction>* kept) {
  const LogScope scope("tile " + k.name());
  TileResult r;
  try {
    Timer t;
    TileInputs in = read_tile_inputs(c, k, nullptr, &copy, kept);
    fs::create_directories(file.parent_path());
    r = build_tile(c.cfg, c.plan, c.lakes, k, std::move(in.own), c.cut.tiles.at(k), in.borders, in.ids,
                   c.store, &file, *kept ? &**kept : nullptr);
    r.entry.col = k.col;
    r.entry.row = k.row;
    r.entry.input_hash = in.hash;
    r.input_hash = in.hash;
    spdlog::debug("built ahead of its borders in {:.2f} s", t.seconds());
  } catch (const std::exception& e) {  // evaluated again in the round, where it reports
    r = TileResult{};
    r.status = TileResult::Status::failed;
    spdlog::debug("built ahead of its borders: {}", e.what());
  }
  kept->reset();  // used, or of no use any more
  r.key = k;
  return r;
}

// Takes a tile built ahead as its evaluation: its file becomes tiles/C_R.tnt, recorded
// as evaluate_tile records a build. False (nothing taken) if the file cannot be moved.
bool take_built_ahead(const RoundContext& c, const TileResult& r, const fs::path& file) {
  const TileKey& k = r.key;
  const LogScope scope("tile " + k.name());
  try {
    record_building(c, k);
    if (!r.entry.file.empty()) {
      fs::rename(file, c.store / r.entry.file);
      if (c.syncer) c.syncer->add(c.store / r.entry.file);
    }
  } catch (const std::exception& e) {
    spdlog::debug("built ahead, not taken: {}", e.what());
    return false;
  }
  record_built(c, k, r, r.input_hash);
  spdlog::info("{} samples, built ahead of its borders{}{}", r.samples,
               r.first_level_resumed ? ", first level from its checkpoint" : "",
               r.vetoes.empty() ? "" : fmt::format(", {} border vetoes", r.vetoes.size()));
  return true;
}

// Tiles through a bounded pipeline: at most threads + 1 tiles in memory. The sink is
// serial and in order, so results come in the order of `keys` whatever finishes first.
std::vector<TileResult> evaluate_tiles(const RoundContext& c, const std::vector<TileKey>& keys,
                                       bool first_round, bool build_anyway,
                                       const std::function<void(const TileResult&)>& done,
                                       const std::map<TileKey, const TileResult*>& adopt = {}) {
  std::vector<TileResult> results;
  std::size_t next = 0;
  // Results are taken in tile order, so a token stays in flight from a tile's start until
  // every tile before it is done. With as many tokens as tiles, a thread that finishes
  // goes on to the next tile while a slower one before it runs (with threads + 1 it
  // waited). At most `threads` tiles are built at once; a finished one waiting for its
  // turn holds only its small TileResult.
  tbb::parallel_pipeline(
      std::max<std::size_t>(static_cast<std::size_t>(c.threads) + 1, keys.size()),
      tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order,
                                          [&](tbb::flow_control& fc) -> std::size_t {
                                            if (next >= keys.size()) {
                                              fc.stop();
                                              return 0;
                                            }
                                            return next++;
                                          }) &
          tbb::make_filter<std::size_t, TileResult>(tbb::filter_mode::parallel,
                                                    [&](std::size_t i) {
                                                      const auto it = adopt.find(keys[i]);
                                                      return evaluate_tile(
                                                          c, keys[i], first_round, build_anyway,
                                                          it == adopt.end() ? nullptr : it->second);
                                                    }) &
          tbb::make_filter<TileResult, void>(tbb::filter_mode::serial_in_order, [&](TileResult r) {
            done(r);
            results.push_back(std::move(r));
          }));
  return results;
}

// Applies vetoes: each vetoed border point is kept at every level from now on (its
// border file is written with the final keep-sets after the last round). Returns the
// tiles that share a changed border, in canonical order (row-major from the south-
// west), for the next round.
std::vector<TileKey> apply_vetoes(const JobPlan& plan, std::vector<BorderData>& borders,
                                  const std::vector<std::pair<std::size_t, std::size_t>>& vetoes,
                                  std::set<std::pair<std::size_t, std::size_t>>* changed_points) {
  std::set<std::size_t> changed;
  for (const auto& [b, i] : vetoes)
    if (b < borders.size() && i < borders[b].min_level.size() && borders[b].min_level[i] != 0) {
      borders[b].min_level[i] = 0;
      changed.insert(b);
      changed_points->insert({b, i});
    }
  std::set<std::pair<int, int>> tiles;  // (row, col)
  for (const std::size_t b : changed)
    for (const TileKey& t : border_tiles(plan.scheme, plan.borders[b])) tiles.insert({t.row, t.col});
  std::vector<TileKey> out;
  for (const auto& [r, c] : tiles) out.push_back({c, r});
  return out;
}

// Whether a tile of the next round keeps its last build: every point that changed on
// its borders is one it vetoed itself in the round just done (built or reused, so that
// file is the build of that round). Such a tile tried the removal, failed, changed
// nothing and kept the point locked at every coarser level, which is exactly what the
// new keep-set (the point kept at every level) asks: its build from the new keep-sets
// is the same file and vetoes nothing.
bool keeps_its_build(const TileKey& k, const TileResult& last,
                     const std::set<std::pair<std::size_t, std::size_t>>& changed,
                     const std::map<BorderKey, std::size_t>& border_index) {
  if (last.entry.file.empty() ||
      (last.status != TileResult::Status::built && last.status != TileResult::Status::reused))
    return false;
  const std::set<std::pair<std::size_t, std::size_t>> own(last.vetoes.begin(), last.vetoes.end());
  for (const BorderKey& b : tile_borders(k)) {
    const std::size_t bi = border_index.at(b);
    for (auto p = changed.lower_bound({bi, 0}); p != changed.end() && p->first == bi; ++p)
      if (!own.count(*p)) return false;
  }
  return true;
}

// The tiles of `todo` that keep their last build. TNM_TEST_NO_ADOPT=1 builds them
// again instead (the test that both give the same store).
std::map<TileKey, const TileResult*> adoptable_tiles(
    const std::vector<TileKey>& todo, const std::map<TileKey, TileResult>& last,
    const std::set<std::pair<std::size_t, std::size_t>>& changed,
    const std::map<BorderKey, std::size_t>& border_index) {
  std::map<TileKey, const TileResult*> out;
  if (env_is("TNM_TEST_NO_ADOPT", "1")) return out;
  for (const TileKey& k : todo)
    if (const auto it = last.find(k);
        it != last.end() && keeps_its_build(k, it->second, changed, border_index))
      out[k] = &it->second;
  return out;
}

// The first two rounds, the second overlapped with the first: a tile is evaluated
// again as soon as it and every tile sharing a border with it are done with the first
// round. Its borders' keep-sets are then final for the second round (a border changes
// only by the vetoes of its own tiles), so the evaluation is exactly the one rounds run
// one after the other give; a thread that would wait for the first round's slowest
// tile takes a second-round tile instead. At most `threads` tiles are evaluated at once,
// the first round's in `keys` order, then the second's as they become ready (they are
// the shorter ones: they start from the first level's checkpoint).
// With second = false (a shard) only the first round runs. A failed tile stops the
// second round from starting (the run ends after the first: throw_if_failed).
struct FirstRounds {
  std::vector<TileResult> first;   // in `keys` order
  std::vector<TileResult> second;  // in canonical order (row-major from the south-west)
  std::size_t adopted = 0;         // second-round tiles that kept their build
};

FirstRounds evaluate_first_rounds(const RoundContext& c, const std::vector<TileKey>& keys, bool second,
                                  const std::set<TileKey>& planned, std::vector<BorderData>& borders,
                                  std::map<TileKey, std::vector<TileEvaluation>>& history,
                                  const std::function<void(std::size_t)>& more_tiles,
                                  const std::function<void(const TileResult&)>& done) {
  FirstRounds out;
  out.first.resize(keys.size());
  for (const TileKey& k : keys) history[k];  // no insertion while evaluations read it
  std::map<TileKey, std::size_t> index;
  for (std::size_t i = 0; i < keys.size(); ++i) index[keys[i]] = i;
  // Tiles of the first round still running on each border, and borders still open
  // around each tile (a border with no tile evaluated here never changes).
  std::vector<int> open_on_border(borders.size(), 0);
  std::vector<int> open_borders(keys.size(), 0);
  for (std::size_t i = 0; i < keys.size(); ++i)
    for (const BorderKey& b : tile_borders(keys[i])) ++open_on_border[c.border_index.at(b)];
  for (std::size_t i = 0; i < keys.size(); ++i)
    open_borders[i] = static_cast<int>(tile_borders(keys[i]).size());
  std::set<std::pair<std::size_t, std::size_t>> changed;  // points the first round's vetoes changed
  const bool no_adopt = env_is("TNM_TEST_NO_ADOPT", "1");
  // Tests: TNM_TEST_NO_AHEAD=1 builds nothing ahead; TNM_TEST_AHEAD_FIRST=1 builds a
  // tile ahead whenever one can be (before any other tile), so that one thread takes
  // and drops builds ahead deterministically.
  const bool no_ahead = env_is("TNM_TEST_NO_AHEAD", "1");
  const bool ahead_first = env_is("TNM_TEST_AHEAD_FIRST", "1");
  // TNM_TEST_KEEP=1: every first-round tile keeps its construction (see the runner), so
  // that with one thread building ahead first, evaluations from a kept one are made.
  const bool keep_all = env_is("TNM_TEST_KEEP", "1");

  struct Job {
    std::size_t tile;  // index in keys
    const TileResult* adopt = nullptr;
    bool keep = false;  // keep the construction for the tile's next evaluation
  };
  std::mutex m;
  // First-round tiles in `keys` order, except that one sharing a border with a finished
  // tile that vetoed a removal on it goes first: it will be evaluated again, and so its
  // second evaluation comes early, among first-round tiles, instead of after the last
  // of them with other threads idle (this orders only when tiles run, never what they
  // build).
  std::size_t next_first = 0, first_left = keys.size(), runners = 0;
  std::vector<char> started(keys.size(), 0);
  std::set<std::size_t> urgent;
  const auto take_first = [&]() {
    std::size_t t = 0;
    if (!urgent.empty()) {
      t = *urgent.begin();
      urgent.erase(urgent.begin());
    } else {
      while (started[next_first]) ++next_first;
      t = next_first;
    }
    started[t] = 1;
    --first_left;
    return t;
  };
  std::vector<Job> ready;  // second-round tiles whose borders are final
  std::map<TileKey, TileResult> second_results;
  // Built ahead: a thread with nothing else to do builds a tile that a changed border
  // already sends to the second round, from a copy of its borders while a neighbour's
  // first round still runs; taken if its borders end as copied (the same inputs: the
  // same file and vetoes), else the tile is evaluated as usual.
  struct Ahead {
    std::vector<BorderData> borders;  // as copied
    fs::path file;
    TileResult result;
    bool done = false, wanted = false;  // wanted: its borders became final meanwhile
  };
  std::map<std::size_t, Ahead> ahead;
  std::vector<char> finished(keys.size(), 0);  // first round done
  const auto same_borders = [&](std::size_t t) {
    const Ahead& a = ahead.at(t);
    std::size_t j = 0;
    for (const BorderKey& b : tile_borders(keys[t])) {
      const BorderData& now = borders[c.border_index.at(b)];
      const BorderData& then = a.borders[j++];
      if (now.min_level != then.min_level || now.flags != then.flags || now.points != then.points)
        return false;
    }
    return true;
  };
  // Under m, once tile t's borders are final: its build ahead taken, or t queued.
  const auto decide = [&](std::size_t t) {
    Ahead& a = ahead.at(t);
    if (a.result.status != TileResult::Status::failed && same_borders(t) &&
        take_built_ahead(c, a.result, a.file)) {
      done(a.result);
      second_results[a.result.key] = std::move(a.result);
      return;
    }
    std::error_code ec;
    fs::remove(a.file, ec);
    ready.push_back({t, nullptr});
  };
  bool failed = false;
  const std::size_t threads = static_cast<std::size_t>(std::max(1, c.threads));
  tbb::task_group group;

  // A tile's first round is done (under m): its borders whose tiles are all done take
  // their vetoes, and a tile whose borders are all final goes to the second round if
  // one of them changed.
  const auto first_done = [&](std::size_t i) {
    const TileResult& r = out.first[i];
    finished[i] = 1;
    if (r.status == TileResult::Status::failed) failed = true;
    if (!second || failed) return;
    for (const BorderKey& b : tile_borders(keys[i])) {
      const std::size_t bi = c.border_index.at(b);
      if (std::none_of(r.vetoes.begin(), r.vetoes.end(), [&](const auto& v) { return v.first == bi; }))
        continue;
      for (const TileKey& t : border_tiles(c.plan.scheme, b))
        if (const auto it = index.find(t); it != index.end() && !started[it->second])
          urgent.insert(it->second);
    }
    for (const BorderKey& b : tile_borders(keys[i])) {
      const std::size_t bi = c.border_index.at(b);
      if (--open_on_border[bi] > 0) continue;
      std::vector<std::pair<std::size_t, std::size_t>> on_b;
      std::vector<std::size_t> around;
      for (const TileKey& t : border_tiles(c.plan.scheme, b))
        if (const auto it = index.find(t); it != index.end()) {
          around.push_back(it->second);
          for (const auto& v : out.first[it->second].vetoes)
            if (v.first == bi) on_b.push_back(v);
        }
      std::set<std::pair<std::size_t, std::size_t>> now;
      apply_vetoes(c.plan, borders, on_b, &now);
      changed.insert(now.begin(), now.end());
      for (const std::size_t t : around) {
        if (--open_borders[t] > 0) continue;
        bool touched = false;
        for (const BorderKey& tb : tile_borders(keys[t])) {
          const std::size_t tbi = c.border_index.at(tb);
          const auto p = changed.lower_bound({tbi, 0});
          touched = touched || (p != changed.end() && p->first == tbi);
        }
        if (!touched || !planned.count(keys[t])) continue;
        const bool keeps = !no_adopt && keeps_its_build(keys[t], out.first[t], changed, c.border_index);
        out.adopted += keeps;
        more_tiles(1);
        if (const auto a = ahead.find(t); a != ahead.end() && !keeps) {
          if (a->second.done)
            decide(t);
          else
            a->second.wanted = true;
          continue;
        }
        ready.push_back({t, keeps ? &out.first[t] : nullptr});
      }
    }
  };
  // Under m: a tile to build ahead, or kNoTile. One done with its first round, one of
  // whose borders is final and changed (so it will be evaluated again) while another is
  // still open, not one that keeps its build, nor one an earlier run recorded (its
  // evaluation may then reuse what that run knew instead of building).
  // Tiles whose construction a thread holds (see the runner) are left to that thread:
  // `mine` is the asking thread's (or kNoTile), tried first.
  constexpr std::size_t kNoTile = std::numeric_limits<std::size_t>::max();
  std::set<std::size_t> held;
  const auto can_go_ahead = [&](std::size_t t) {
    if (!finished[t] || open_borders[t] == 0 || ahead.count(t) || !planned.count(keys[t]) ||
        out.first[t].status == TileResult::Status::failed || c.resume.find(keys[t]))
      return false;
    bool touched = false;
    for (const BorderKey& tb : tile_borders(keys[t])) {
      const std::size_t tbi = c.border_index.at(tb);
      const auto p = changed.lower_bound({tbi, 0});
      touched = touched || (p != changed.end() && p->first == tbi);
    }
    return touched && !keeps_its_build(keys[t], out.first[t], changed, c.border_index);
  };
  const auto ahead_candidate = [&](std::size_t mine) -> std::size_t {
    if (!second || failed || no_ahead) return kNoTile;
    if (mine != kNoTile && can_go_ahead(mine)) return mine;
    for (std::size_t t = 0; t < keys.size(); ++t)
      if (!held.count(t) && can_go_ahead(t)) return t;
    return kNoTile;
  };
  // Under m: whether a tile of the first round shares a border with a finished one that
  // vetoed a removal on it. Unless it vetoed the same points, it will be evaluated again.
  const auto neighbour_vetoed = [&](std::size_t t) {
    for (const BorderKey& b : tile_borders(keys[t])) {
      const std::size_t bi = c.border_index.at(b);
      for (const TileKey& u : border_tiles(c.plan.scheme, b))
        if (const auto it = index.find(u); it != index.end() && it->second != t && finished[it->second])
          for (const auto& v : out.first[it->second].vetoes)
            if (v.first == bi) return true;
    }
    return false;
  };
  // A runner takes the next first-round tile, else a ready second-round one, else builds
  // one ahead, and ends when there is none; a tile that makes others ready starts
  // runners up to `threads`.
  //
  // A first-round tile that a finished neighbour's veto already sends to the second keeps
  // its construction on its thread, and that thread evaluates it again next (ready, or
  // built ahead of its open borders) without reading and constructing it again. Taking
  // any other build drops it first, so a thread holds at most one copy of its own
  // tile's model, and only while it builds that tile (a single thread keeps none); at
  // most kMaxKept copies exist at once.
  std::size_t keeping = 0;  // first-round builds running that keep their construction
  std::function<void()> runner = [&] {
    std::optional<Construction> kept;
    for (;;) {
      Job job;
      bool first_round = false;
      std::size_t ahead_tile = kNoTile;
      bool drop = false;  // what this thread holds: not for the job taken
      {
        const std::lock_guard lock(m);
        const std::size_t mine = kept ? index.at(kept->key) : kNoTile;
        // What this thread holds goes first: its tile once ready, or built ahead.
        const auto own =
            std::find_if(ready.begin(), ready.end(), [&](const Job& j) { return j.tile == mine; });
        const bool own_ahead = mine != kNoTile && own == ready.end() && ahead_candidate(mine) == mine;
        const std::size_t t_ahead = own_ahead                        ? mine
                                    : first_left == 0 || ahead_first ? ahead_candidate(mine)
                                                                     : kNoTile;
        // Else the first ready tile no other thread holds.
        const auto other =
            std::find_if(ready.begin(), ready.end(), [&](const Job& j) { return !held.count(j.tile); });
        const auto go_ahead = [&](std::size_t t) {
          Ahead& a = ahead[t];
          for (const BorderKey& b : tile_borders(keys[t])) a.borders.push_back(borders[c.border_index.at(b)]);
          a.file = c.store / "checkpoints" / (keys[t].name() + ".ahead.tnt");
          ahead_tile = t;
          drop = t != mine;
        };
        if (own != ready.end() && !failed) {
          job = *own;
          ready.erase(own);
        } else if (own_ahead) {
          go_ahead(mine);
        } else if (first_left > 0 && !(ahead_first && t_ahead != kNoTile)) {
          job.tile = take_first();
          first_round = true;
          // Not with one thread: its copy would be held while it builds (memory).
          job.keep =
              second &&
              (keep_all || (threads > 1 && held.size() + keeping < kMaxKept && neighbour_vetoed(job.tile)));
          keeping += job.keep;
          drop = true;
        } else if (other != ready.end() && !failed && !(ahead_first && t_ahead != kNoTile)) {
          job = *other;
          ready.erase(other);
          drop = !job.adopt;  // a tile that keeps its build builds nothing
        } else if (t_ahead != kNoTile) {
          go_ahead(t_ahead);
        } else {
          held.erase(mine);
          --runners;
          return;
        }
        if (drop) held.erase(mine);
      }
      if (drop) kept.reset();
      if (ahead_tile != kNoTile) {
        Ahead& a = ahead.at(ahead_tile);  // (map nodes stay put; only this thread writes a)
        TileResult built = build_ahead(c, keys[ahead_tile], a.borders, a.file, &kept);
        const std::lock_guard lock(m);
        held.erase(ahead_tile);
        a.result = std::move(built);
        a.done = true;
        if (a.wanted) decide(ahead_tile);
        const std::size_t waiting = ready.size() + first_left;
        const std::size_t start = std::min(waiting, threads - runners);
        runners += start;
        for (std::size_t k = 0; k < start; ++k) group.run(runner);
        continue;
      }
      const bool mine = kept && kept->key == keys[job.tile];
      TileResult r = evaluate_tile(c, keys[job.tile], first_round, false, job.adopt,
                                   mine || !kept ? &kept : nullptr, job.keep);
      std::size_t start = 0;
      {
        const std::lock_guard lock(m);
        if (mine && !kept) held.erase(job.tile);
        if (job.keep && kept) held.insert(job.tile);
        keeping -= job.keep;
        done(r);
        if (first_round) {
          history[r.key].push_back({r.input_hash, veto_names(c, r.vetoes)});
          out.first[job.tile] = std::move(r);
          first_done(job.tile);
        } else {
          second_results[r.key] = std::move(r);
        }
        const std::size_t waiting = ready.size() + first_left;
        start = std::min(waiting, threads - runners);
        runners += start;
      }
      for (std::size_t k = 0; k < start; ++k) group.run(runner);
    }
  };
  runners = std::min(threads, keys.size());
  for (std::size_t k = 0; k < runners; ++k) group.run(runner);
  group.wait();
  for (auto& [k, r] : second_results) out.second.push_back(std::move(r));
  std::stable_sort(out.second.begin(), out.second.end(), [](const TileResult& a, const TileResult& b) {
    return std::tie(a.key.row, a.key.col) < std::tie(b.key.row, b.key.col);
  });
  return out;
}

// What the shards of the latest split left: their tiles, the pre-pass summary and the
// border vetoes of their first round.
struct ShardParts {
  std::vector<ManifestTile> entries;
  nlohmann::json prepass;
  InputReport qa;  // every shard's bad samples, merged (the features are the same in each)
  std::vector<std::pair<std::string, std::size_t>> vetoes;  // (border name, point index)
};

ShardParts read_shard_parts(const fs::path& store) {
  // The shard manifests of the latest split: every I of N must be there.
  int n = 0;
  for (const auto& f : fs::directory_iterator(store)) {
    int i = 0, c = 0;
    if (std::sscanf(f.path().filename().string().c_str(), "manifest.shard-%d-of-%d.json", &i, &c) == 2)
      n = std::max(n, c);
  }
  if (n == 0)
    throw RuntimeError(store.string() + ": no shard manifests (manifest.shard-I-of-N.json) to finalize");
  ShardParts out;
  for (int i = 1; i <= n; ++i) {
    const fs::path f = store / fmt::format("manifest.shard-{}-of-{}.json", i, n);
    if (!fs::exists(f))
      throw RuntimeError(
          fmt::format("{}: shard {}/{} has not finished (no {}); run it, then --finalize again",
                      store.string(), i, n, f.filename().string()));
    const Manifest part = read_manifest_file(f);
    if (i == 1) out.prepass = part.summary;
    const InputReport part_qa = input_report_from_json(part.summary.value("qa_input", nlohmann::json()));
    if (i == 1) out.qa.features = part_qa.features;
    out.qa.merge_samples(part_qa);
    out.entries.insert(out.entries.end(), part.tiles.begin(), part.tiles.end());
    if (part.summary.contains("border_vetoes"))
      for (const auto& v : part.summary["border_vetoes"])
        out.vetoes.push_back({v.at(0).get<std::string>(), v.at(1).get<std::size_t>()});
  }
  out.prepass.erase("border_vetoes");
  out.prepass.erase("qa_input");
  std::sort(out.vetoes.begin(), out.vetoes.end());
  out.vetoes.erase(std::unique(out.vetoes.begin(), out.vetoes.end()), out.vetoes.end());
  return out;
}

}  // namespace

void write_outputs(const JobConfig& cfg, RunSummary* sum);

namespace {

// A round in which tiles failed ends the run: manifest.json is left as it was (the last
// finished run); the tiles built are kept with their records, so --resume redoes only
// the failed ones.
void throw_if_failed(const std::vector<TileResult>& results, RunSummary& sum) {
  const TileResult* first = nullptr;
  std::size_t failed = 0, built = 0, reused = 0;
  for (const TileResult& r : results) {
    if (r.status == TileResult::Status::failed) {
      ++failed;
      if (!first) first = &r;
    }
    built += r.status == TileResult::Status::built;
    reused += r.status == TileResult::Status::reused;
  }
  if (!first) return;
  sum.tiles_failed = failed;
  throw Error(
      first->error_code,
      fmt::format("{} of {} tile(s) failed (first: tile {}: {}); tiles {} built, {} unchanged, {} failed; "
                  "the ones done are kept: fix the cause and run again with --resume",
                  failed, results.size(), first->key.name(), first->error, built, reused, failed));
}

// manifest.json and the outputs from the shards' tiles (no shard vetoed anything).
RunSummary finalize_from_parts(const JobConfig& cfg, const JobPlan& plan, const ShardParts& parts);
void sync_store_files(const fs::path& store, const JobPlan& plan);

}  // namespace

RunSummary run_tiled_job(const JobConfig& cfg, const JobPlan& plan, const TiledOptions& opt) {
  // --finalize: when no shard vetoed a border removal, the shards' tiles are final;
  // otherwise the whole job runs again as a resume (the pre-pass is deterministic, and
  // every shard tile is reused from its record) and the vetoed rounds continue from
  // the shards' tiles, exactly as in one whole run.
  bool resume = opt.resume;
  if (opt.finalize_only) {
    const ShardParts parts = read_shard_parts(cfg.job.output);
    if (parts.vetoes.empty()) return finalize_from_parts(cfg, plan, parts);
    resume = true;
  }
  const bool whole = opt.shard.count == 1;
  RunSummary sum;
  sum.store = cfg.job.output;
  sum.crs_name = plan.crs_name;
  sum.warnings = plan.warnings;
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                              static_cast<std::size_t>(opt.threads));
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
  Timer part;
  for (const auto& n : cfg.networks) {
    std::vector<std::string> w;
    nets.push_back({n, read_network(n, base, plan.wkt, plan.outline, cfg.rules.on_bad_feature, &w)});
    check_network_features(nets.back(), cfg.rules, &w);
    sum.warnings.insert(sum.warnings.end(), w.begin(), w.end());
  }
  spdlog::debug("networks: read and checked in {:.3f} s", part.seconds());
  part.reset();
  qa.features = skipped_features(nets);
  ConstructionReport net_report;
  const auto sampler = make_sampler(cfg, plan);
  spdlog::debug("networks: terrain sampler in {:.3f} s", part.seconds());
  part.reset();
  prepare_network_heights(nets, sampler, cfg.rules, &net_report);
  sum.warnings.insert(sum.warnings.end(), net_report.warnings.begin(), net_report.warnings.end());
  spdlog::debug("networks: heights in {:.3f} s", part.seconds());
  part.reset();
  snap_to_grid_lines(nets, plan.scheme, snap_eps(plan));
  const LakeLevels lakes(nets);
  CutNetworks cut = cut_networks(nets, plan.scheme, lakes, cfg.rules);
  spdlog::debug("networks: lakes and cut at the tile borders in {:.3f} s", part.seconds());
  nets.clear();
  stage("networks");

  ensure_directory(store / "borders");
  ensure_directory(store / "tiles");
  // A killed run's temporary files (never read) go; with shards, other processes may
  // be writing theirs on another machine, so only a whole run cleans up.
  if (whole)
    if (const std::size_t n = remove_stale_temporaries(store))
      spdlog::info("removed {} stale temporary file(s)", n);

  // Corners, then borders (each a pure function of its own data), in parallel. The
  // border files are written after the tile rounds, with their final keep-sets.
  std::map<std::pair<int, int>, std::optional<Vec3>> corners;
  for (int r = 0; r <= plan.scheme.rows; ++r)
    for (int c = 0; c <= plan.scheme.cols; ++c) corners[{c, r}];
  std::vector<std::pair<int, int>> corner_keys;
  for (const auto& [k, v] : corners) corner_keys.push_back(k);
  std::vector<std::optional<Vec3>> corner_values(corner_keys.size());
  ThreadReaders readers(cfg, plan);  // for the corners and the borders
  const auto reader = [&]() -> WindowReader& { return readers.local(); };
  tbb::parallel_for(std::size_t{0}, corner_keys.size(), [&](std::size_t i) {
    const auto [c, r] = corner_keys[i];
    corner_values[i] =
        corner_vertex(cfg, plan, lakes, reader(), {plan.scheme.line_x(c), plan.scheme.line_y(r)});
  });
  // A network through a corner gives the corner its height, as it gives every border
  // point it passes (resolve_border_heights): the tiles' topology gives that vertex the
  // network's z, and a corner left at the ground's z under a river lowered below it
  // made the four tiles and their borders disagree there.
  for (std::size_t i = 0; i < corner_keys.size(); ++i) {
    if (corner_values[i])
      if (const auto it = cut.heights.find({corner_values[i]->x, corner_values[i]->y});
          it != cut.heights.end())
        corner_values[i]->z = it->second;
    corners[corner_keys[i]] = corner_values[i];
  }
  std::vector<BorderData> borders(plan.borders.size());
  std::vector<char> border_unchanged(plan.borders.size(), 0);
  static const BorderNetworks kNoNetworks;
  tbb::parallel_for(std::size_t{0}, plan.borders.size(), [&](std::size_t i) {
    const LogScope scope("border " + plan.borders[i].name());
    const auto it = cut.borders.find(plan.borders[i]);
    const BorderNetworks& border_nets = it == cut.borders.end() ? kNoNetworks : it->second;
    const BorderInputs in =
        border_inputs(cfg, plan, lakes, reader(), plan.borders[i], corners, border_nets, config_hash);
    borders[i] = build_border(cfg, plan, lakes, plan.borders[i], in, border_nets);
    border_unchanged[i] =
        resume && same_border_inputs(store / "borders" / (borders[i].name + ".tnb"), in.hash);
  });
  readers.clear();  // their inputs closed before the tiles open theirs
  std::map<BorderKey, std::size_t> border_index;
  for (std::size_t i = 0; i < plan.borders.size(); ++i) border_index[plan.borders[i]] = i;
  sum.borders_reused =
      static_cast<std::size_t>(std::count(border_unchanged.begin(), border_unchanged.end(), 1));
  sum.borders_built = plan.borders.size() - sum.borders_reused;
  stage("borders");

  // Tiles, in rounds: a border point whose scheduled removal a tile cannot make within
  // the level's tolerance (a veto) is kept at every level from then on, and the tiles
  // sharing its border are evaluated again, until no tile vetoes (each round only turns
  // scheduled points into kept ones, so this ends; usually after one round). A shard
  // runs the first round for its tiles and leaves the vetoes to --finalize. With
  // --resume every evaluation first looks for its input hash in the store's records.
  std::vector<TileKey> keys;
  for (const auto& tp : plan.tiles) keys.push_back(tp.key);
  const std::set<TileKey> planned(keys.begin(), keys.end());
  const TileKey first_tile = keys.front();
  keys = select_shard(keys, opt.shard);
  const ResumeState records(store, resume);
  std::map<TileKey, std::vector<TileEvaluation>> history;
  std::map<TileKey, TileResult> last;  // each tile's latest evaluation
  std::set<TileKey> built;             // tiles built at least once by this run
  std::vector<std::pair<std::size_t, std::size_t>> vetoes, first_vetoes;
  BackgroundSync syncer;  // the tile files made durable while the job goes on
  ThreadReaders tile_readers(cfg, plan);
  const RoundContext ctx{cfg,   plan,    lakes,   cut,        borders,     border_index, config_hash,
                         store, records, history, first_tile, opt.threads, &syncer,      &tile_readers};
  // Progress: tiles done out of tiles to evaluate (a round of vetoes adds its tiles).
  std::size_t tiles_total = 0, tiles_done = 0, cells_done = 0;
  Timer tiles_timer;
  auto tile_done = [&](const TileResult& r) {
    ++tiles_done;
    cells_done += r.samples;
    const double secs = std::max(tiles_timer.seconds(), 1e-9);
    const std::string msg =
        fmt::format("tiles {}/{}, {:.3g} cells/s", tiles_done, tiles_total, cells_done / secs);
    opt.progress(static_cast<double>(tiles_done) / std::max<std::size_t>(tiles_total, 1), msg.c_str());
  };
  auto take = [&](std::vector<TileResult> results, bool first_round) {
    throw_if_failed(results, sum);
    for (TileResult& r : results) {
      if (r.status == TileResult::Status::built) built.insert(r.key);
      vetoes.insert(vetoes.end(), r.vetoes.begin(), r.vetoes.end());
      if (!first_round) history[r.key].push_back({r.input_hash, veto_names(ctx, r.vetoes)});
      if (first_round) qa.merge_samples(r.qa);
      r.qa = InputReport{};
      last[r.key] = std::move(r);
    }
  };
  tiles_total = keys.size();
  FirstRounds rounds = evaluate_first_rounds(
      ctx, keys, whole, planned, borders, history, [&](std::size_t n) { tiles_total += n; }, tile_done);
  take(std::move(rounds.first), true);  // (the first round's history is recorded as it goes)
  first_vetoes = vetoes;
  if (!vetoes.empty() && whole) {
    sum.border_vetoes += vetoes.size();
    ++sum.border_rounds;
    spdlog::info("border vetoes: {} points kept, {} tiles to evaluate again ({} keep their build)",
                 vetoes.size(), rounds.second.size(), rounds.adopted);
    vetoes.clear();
    take(std::move(rounds.second), false);
  }
  // Later rounds (rare), one after the other.
  std::map<TileKey, TileResult> previous;  // the round before's results, for adopt
  while (!vetoes.empty() && whole) {
    std::vector<TileKey> todo;
    std::set<std::pair<std::size_t, std::size_t>> changed;
    for (const TileKey& k : apply_vetoes(plan, borders, vetoes, &changed))
      if (planned.count(k)) todo.push_back(k);
    previous = last;
    const auto adopt = adoptable_tiles(todo, previous, changed, border_index);
    sum.border_vetoes += vetoes.size();
    ++sum.border_rounds;
    spdlog::info("border vetoes: {} points kept, {} tiles to evaluate again ({} keep their build)",
                 vetoes.size(), todo.size(), adopt.size());
    vetoes.clear();
    tiles_total += todo.size();
    take(evaluate_tiles(ctx, todo, false, false, tile_done, adopt), false);
  }
  // A tile whose last evaluation only took the vetoes an earlier run recorded is built
  // now (deterministically: the same file and vetoes). The history keeps one entry.
  std::vector<TileKey> deferred;
  for (const TileKey& k : keys)
    if (last.at(k).status == TileResult::Status::vetoes_known) deferred.push_back(k);
  if (!deferred.empty()) {
    tiles_total += deferred.size();
    std::vector<TileResult> results = evaluate_tiles(ctx, deferred, false, true, tile_done);
    throw_if_failed(results, sum);
    for (TileResult& r : results) {
      built.insert(r.key);
      last[r.key] = std::move(r);
    }
  }
  // The checkpoints only serve the rounds (a shard leaves them to --finalize). Removed
  // in parallel: an unlink of one (about 5 bytes a cell, in the page cache) took 0.5 ms,
  // 8 ms for 16 tiles on one thread while the other waited.
  if (whole) {
    std::error_code ec;
    std::vector<fs::path> files;
    for (fs::directory_iterator it(store / "checkpoints", ec), end; !ec && it != end; it.increment(ec))
      files.push_back(it->path());
    tbb::parallel_for(std::size_t{0}, files.size(), [&](std::size_t i) {
      std::error_code e;
      fs::remove(files[i], e);
    });
    fs::remove_all(store / "checkpoints", ec);
  }
  // Each tile's record: its file and exactly this run's evaluations, as a fresh run
  // writes it; and the border files with their final keep-sets.
  tbb::parallel_for(std::size_t{0}, keys.size(), [&](std::size_t i) {
    const TileKey& k = keys[i];
    const TileRecord rec{last.at(k).entry, history.at(k), last.at(k).content_hash};
    const TileRecord* old = records.find(k);  // as loaded: a tile built now rewrote its record
    if (!resume || built.count(k) || !old || to_json(*old) != to_json(rec) ||
        !fs::exists(tile_record_path(store, k)))
      records.record(k, rec);
  });
  tbb::parallel_for(std::size_t{0}, borders.size(), [&](std::size_t i) {
    const fs::path file = store / "borders" / (borders[i].name + ".tnb");
    const std::string bytes = encode_border(borders[i]);
    std::error_code ec;
    if (resume && fs::file_size(file, ec) == bytes.size() && !ec) {
      try {
        if (read_file(file) == bytes) return;
      } catch (const Error&) {
      }
    }
    write_file_atomic(file, bytes, Durability::deferred);
  });
  tile_readers.clear();
  stage("tiles");

  std::vector<ManifestTile> entries;
  for (const TileKey& k : keys) {
    const TileResult& r = last.at(k);
    if (r.entry.file.empty())
      ++sum.tiles_empty;
    else if (built.count(k))
      ++sum.tiles_built;
    else
      ++sum.tiles_reused;
    if (!r.entry.file.empty()) entries.push_back(r.entry);
  }
  if (whole && entries.empty())
    throw InputError(fmt::format("{}: no valid sample in the domain (all nodata{})", terrain_names(cfg),
                                 qa.samples_skipped.empty() ? "" : ", or every sample skipped as bad"));
  sum.samples_skipped = qa.skipped_count() - qa.features.size();
  sum.features_skipped = qa.features.size();
  nlohmann::json prepass = {{"river_violations", net_report.river_violations},
                            {"river_fixed", net_report.river_fixed},
                            {"river_max_change", net_report.river_max_change},
                            {"warnings", sum.warnings}};
  if (!whole) {
    // A shard records what it built, its first-round vetoes and its bad samples; `tnm
    // run --finalize` writes the manifest (evaluating the vetoed tiles again first).
    nlohmann::json v = nlohmann::json::array();
    for (const auto& [b, i] : first_vetoes) v.push_back({borders[b].name, i});
    prepass["border_vetoes"] = v;
    Manifest part;
    part.tnm_version = kTnmVersion;
    part.job_name = cfg.job.name;
    part.crs_wkt = plan.wkt;
    part.crs_name = plan.crs_name;
    part.tiles = entries;
    part.summary = prepass;
    part.summary["qa_input"] = to_json(qa);
    sync_store_files(store, plan);
    write_manifest_file(store / fmt::format("manifest.shard-{}-of-{}.json", opt.shard.index, opt.shard.count),
                        part);
    stage("shard");
    return sum;
  }
  finalize_store(cfg, plan, entries, prepass, qa, &sum, false);
  stage("finalize");
  write_outputs(cfg, &sum);
  stage("export");
  return sum;
}

namespace {

// Files the manifest does not account for: tiles and borders of an earlier tiling, a
// tile that has no data any more, records of tiles outside the plan. Removed so that
// the store holds exactly what its manifest says (and equals a fresh run's).
void remove_unlisted_files(const fs::path& store, const JobPlan& plan, const Manifest& man) {
  std::set<std::string> listed;
  for (const auto& t : man.tiles) listed.insert(fs::path(t.file).lexically_normal().string());
  for (const auto& b : man.borders) listed.insert(fs::path(b.file).lexically_normal().string());
  for (const auto& t : plan.tiles) listed.insert((fs::path("tiles") / (t.key.name() + ".json")).string());
  for (const char* dir : {"tiles", "borders"}) {
    std::error_code ec;
    if (!fs::is_directory(store / dir, ec)) continue;
    for (const auto& f : fs::directory_iterator(store / dir, ec)) {
      const std::string ext = f.path().extension().string();
      if (ext != ".tnt" && ext != ".tnb" && ext != ".json") continue;
      const std::string rel = (fs::path(dir) / f.path().filename()).lexically_normal().string();
      if (listed.count(rel)) continue;
      std::error_code rm;
      if (fs::remove(f.path(), rm)) spdlog::info("removed {} (not part of this job any more)", rel);
    }
  }
}

// The tile files, tile records and border files of the plan, written with deferred
// durability, fsynced (in parallel) with their directories: called before a manifest
// (the commit point) that relies on them.
void sync_store_files(const fs::path& store, const JobPlan& plan) {
  std::vector<fs::path> files;
  for (const auto& tp : plan.tiles) {
    files.push_back(store / "tiles" / (tp.key.name() + ".tnt"));
    files.push_back(tile_record_path(store, tp.key));
  }
  for (const BorderKey& b : plan.borders) files.push_back(store / "borders" / (b.name() + ".tnb"));
  tbb::parallel_for(std::size_t{0}, files.size(), [&](std::size_t i) { sync_file(files[i]); });
  for (const char* dir : {"tiles", "borders"}) {
    std::error_code ec;
    if (fs::is_directory(store / dir, ec)) sync_directory(store / dir);
  }
}

}  // namespace

void finalize_store(const JobConfig& cfg, const JobPlan& plan, std::vector<ManifestTile> entries,
                    const nlohmann::json& prepass, const InputReport& qa, RunSummary* sum, bool check_crc) {
  const fs::path store = cfg.job.output;
  std::sort(entries.begin(), entries.end(), [](const ManifestTile& a, const ManifestTile& b) {
    return std::pair{a.row, a.col} < std::pair{b.row, b.col};
  });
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
  Timer part;
  for (const BorderKey& b : plan.borders) {
    const fs::path rel = fs::path("borders") / (b.name() + ".tnb");
    const std::string bytes = read_file(store / rel);
    const BorderData bd = decode_border(bytes, (store / rel).string());
    man.borders.push_back({bd.name, rel.string(), crc32(bytes.data(), bytes.size()), bd.input_hash});
  }
  // Every figure is summed from the tile files' summaries (read in parallel, summed in
  // tile order: the same sums for any thread count), so a run and a sharded run give
  // the same manifest. The decimator measured each level's errors over every sample of
  // the tile; `tnm qa` measures them again independently.
  spdlog::debug("finalize: border files read in {:.3f} s", part.seconds());
  part.reset();
  std::vector<TileSummary> figures(entries.size());
  tbb::parallel_for(std::size_t{0}, entries.size(), [&](std::size_t i) {
    const ManifestTile& e = entries[i];
    std::uint64_t size = 0;
    figures[i] = read_tile_summary(store / e.file, &size);
    bool same = size == e.bytes;
    if (same && check_crc) {
      const std::string bytes = read_file(store / e.file);
      same = bytes.size() == e.bytes && crc32(bytes.data(), bytes.size()) == e.crc32;
    }
    if (!same)
      throw RuntimeError(fmt::format("{}: tile {} changed since it was written ({} mismatch)", store.string(),
                                     e.file, size != e.bytes ? "size" : "checksum"));
  });
  std::uint64_t samples = 0, nodes = 0, links = 0, bridges = 0, snapped = 0;
  std::vector<double> sum2;
  std::vector<std::uint64_t> count;
  for (const TileSummary& f : figures) {
    samples += f.points;
    nodes += f.nodes;
    links += f.links;
    bridges += f.bridges;
    snapped += f.samples_snapped;
    if (man.levels.size() < f.levels.size()) {
      man.levels.resize(f.levels.size());
      sum2.resize(f.levels.size());
      count.resize(f.levels.size());
    }
    for (std::size_t k = 0; k < f.levels.size(); ++k) {
      const TileLevelSummary& t = f.levels[k];
      ManifestLevel& m = man.levels[k];
      m.level = static_cast<int>(k);
      m.tolerance = std::max(m.tolerance, t.tolerance);
      m.horizontal = t.horizontal;
      m.vertices += t.vertices;
      m.triangles += t.triangles;
      m.link_vertices += t.link_vertices;
      m.max_error = std::max(m.max_error, t.max_error);
      sum2[k] += t.rmse * t.rmse * static_cast<double>(f.points);
      count[k] += f.points;
    }
  }
  for (std::size_t k = 0; k < man.levels.size(); ++k)
    man.levels[k].rmse = count[k] ? std::sqrt(sum2[k] / static_cast<double>(count[k])) : 0;
  man.tiles = std::move(entries);
  man.summary = prepass;
  man.summary["samples"] = samples;
  man.summary["cells"] = plan.total_samples;
  man.summary["nodes"] = nodes;
  man.summary["links"] = links;
  man.summary["bridges"] = bridges;
  man.summary["tiles"] = man.tiles.size();
  man.summary["samples_snapped"] = snapped;
  spdlog::debug("finalize: tile summaries read in {:.3f} s", part.seconds());
  part.reset();
  write_input_report(store, qa);
  write_file_atomic(store / "config.yaml", config_to_yaml(cfg));
  spdlog::debug("finalize: input report and config in {:.3f} s", part.seconds());
  part.reset();
  sync_store_files(store, plan);
  spdlog::debug("finalize: store files synced in {:.3f} s", part.seconds());
  part.reset();
  write_manifest(store, man);  // the commit point: the store is now this run's
  remove_unlisted_files(store, plan, man);
  remove_stale_temporaries(store);
  spdlog::debug("finalize: manifest written in {:.3f} s", part.seconds());
  if (sum) {
    sum->samples = samples;
    sum->cells = plan.total_samples;
    sum->nodes = nodes;
    sum->links = links;
    sum->bridges = bridges;
    sum->levels.clear();
    for (const auto& m : man.levels)
      sum->levels.push_back(
          {m.level, m.tolerance, m.max_error, m.rmse, m.vertices, m.triangles, m.link_vertices});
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
    fs::path path = out.path.empty()
                        ? cfg.job.output / "exports" /
                              fmt::format("level{}.{}", eo.level, store_export_extension(out.format))
                        : out.path;
    if (out.format == "tiles3d" && out.path.empty()) path = cfg.job.output / "exports" / "tiles3d";
    fs::create_directories(path.parent_path());
    if (out.format == "ply")
      export_ply(tiles, eo, path);
    else if (out.format == "obj")
      export_obj(tiles, eo, path);
    else if (out.format == "gpkg")
      export_gpkg(tiles, eo, path);
    else if (out.format == "glb")
      export_glb(tiles, eo, path);
    else if (out.format == "tiles3d")
      export_tiles3d(tiles, eo, level_errors(m), path);
    else if (out.format == "landxml" || out.format == "geojson" || out.format == "geotiff") {
      if (!export_store_output(cfg.job.output, out.format, eo.level, path)) continue;
    } else {
      spdlog::warn("outputs: format '{}' is not implemented yet; skipped", out.format);
      continue;
    }
    sum->exports.push_back(path);
  }
}

namespace {

RunSummary finalize_from_parts(const JobConfig& cfg, const JobPlan& plan, const ShardParts& parts) {
  RunSummary sum;
  sum.store = cfg.job.output;
  sum.crs_name = plan.crs_name;
  std::error_code ec;
  fs::remove_all(fs::path(cfg.job.output) / "checkpoints", ec);  // no round needs them
  finalize_store(cfg, plan, parts.entries, parts.prepass, parts.qa, &sum, true);
  sum.warnings = parts.prepass.value("warnings", std::vector<std::string>{});
  write_outputs(cfg, &sum);
  return sum;
}

}  // namespace

RunSummary finalize_shards(const JobConfig& cfg, const JobPlan& plan) {
  return finalize_from_parts(cfg, plan, read_shard_parts(cfg.job.output));
}

}  // namespace tnm
