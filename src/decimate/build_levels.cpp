#include "decimate/build_levels.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "core/checksum.hpp"
#include "core/error.hpp"
#include "core/timer.hpp"
#include "decimate/decimator.hpp"
#include "decimate/lattice_start.hpp"

namespace tnm {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// The bulk start of a raster's first level keeps its triangles within this share of
// the level's eps (see decimate/lattice_start.hpp); the rest leaves the greedy
// collapses room to choose.
constexpr double kBulkShare = 0.5;

void validate(const TNModel& model, const LevelsSection& levels) {
  if (model.levels.size() != 1)
    throw RuntimeError(fmt::format(
        "decimate: the model must hold exactly one level (the finest), it holds {}", model.levels.size()));
  if (model.finest().chains.size() != model.networks.size())
    throw RuntimeError(fmt::format("decimate: the finest level has chains for {} networks, the model has {}",
                                   model.finest().chains.size(), model.networks.size()));
  if (!levels.tolerances.empty() && !levels.target_percent.empty())
    throw ConfigError("levels: give either tolerances or target_percent, not both");
  const auto& t = levels.tolerances;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!(t[i] >= 0) || !std::isfinite(t[i]))
      throw ConfigError(
          fmt::format("levels.tolerances[{}]: {} (expected a finite value >= 0, metres)", i, t[i]));
    if (i > 0 && t[i] < t[i - 1])
      throw ConfigError(
          fmt::format("levels.tolerances[{}]: {} is below the previous {} (expected fine to coarse, "
                      "non-decreasing)",
                      i, t[i], t[i - 1]));
  }
  const auto& h = levels.horizontal;
  const std::size_t count = std::max(t.size(), levels.target_percent.size());
  if (!h.empty() && h.size() != count)
    throw ConfigError(fmt::format(
        "levels.horizontal: {} values for {} levels (expected one per level, or none)", h.size(), count));
  for (std::size_t i = 0; i < h.size(); ++i) {
    if (!(h[i] >= 0))
      throw ConfigError(fmt::format("levels.horizontal[{}]: {} (expected a value >= 0, metres)", i, h[i]));
    // A coarser chain is a subset of the finer one, so its offset can only grow.
    if (i > 0 && h[i] < h[i - 1])
      throw ConfigError(fmt::format(
          "levels.horizontal[{}]: {} is below the previous {} (expected non-decreasing)", i, h[i], h[i - 1]));
  }
  if (std::max(t.size(), levels.target_percent.size()) > 254)
    throw ConfigError(fmt::format("levels: {} levels (expected at most 254)",
                                  std::max(t.size(), levels.target_percent.size())));
  const auto& p = levels.target_percent;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!(p[i] > 0 && p[i] <= 100))
      throw ConfigError(fmt::format("levels.target_percent[{}]: {} (expected a share in (0, 100])", i, p[i]));
    if (i > 0 && p[i] > p[i - 1])
      throw ConfigError(
          fmt::format("levels.target_percent[{}]: {} is above the previous {} (expected fine to "
                      "coarse, non-increasing)",
                      i, p[i], p[i - 1]));
  }
}

// new_of_old for the points in Morton (Z-)order of their position, ties by id. The
// decimator sweeps by vertex id within an error band, and reads a triangle's samples
// through their ids: in this order the sweep moves through compact regions and a
// triangle's samples lie in few cache lines, where raster order spreads them over as
// many rows (level 1 m of a 4M-cell grid: 8.97 -> 8.24 s, the gap growing with size).
std::vector<VertexId> spatial_order(std::span<const Vec3> p) {
  Box2 box;
  for (const Vec3& q : p) box.expand(q.x, q.y);
  constexpr double kCells = 2097152.0;  // 21 bits per axis
  const double sx = kCells / std::max(box.width(), 1e-300), sy = kCells / std::max(box.height(), 1e-300);
  auto spread = [](std::uint64_t v) {  // bit i -> bit 2i
    v = (v | (v << 16)) & 0x0000FFFF0000FFFFull;
    v = (v | (v << 8)) & 0x00FF00FF00FF00FFull;
    v = (v | (v << 4)) & 0x0F0F0F0F0F0F0F0Full;
    v = (v | (v << 2)) & 0x3333333333333333ull;
    v = (v | (v << 1)) & 0x5555555555555555ull;
    return v;
  };
  auto cell = [](double t) { return static_cast<std::uint64_t>(std::clamp(t, 0.0, kCells - 1)); };
  const auto morton = [&](const Vec3& q) {
    return spread(cell((q.x - box.min_x) * sx)) | (spread(cell((q.y - box.min_y) * sy)) << 1);
  };
  std::vector<VertexId> new_of_old(p.size());
  // Up to 2^22 points (a tile), the 42-bit key and the id share one word: half the
  // memory of (key, id) pairs, the same order.
  constexpr int kIdBits = 22;
  if (p.size() <= (std::size_t{1} << kIdBits)) {
    std::vector<std::uint64_t> key(p.size());
    for (std::size_t v = 0; v < p.size(); ++v) key[v] = morton(p[v]) << kIdBits | v;
    std::sort(key.begin(), key.end());
    const std::uint64_t id_mask = (std::uint64_t{1} << kIdBits) - 1;
    for (std::size_t i = 0; i < key.size(); ++i) new_of_old[key[i] & id_mask] = static_cast<VertexId>(i);
    return new_of_old;
  }
  std::vector<std::pair<std::uint64_t, VertexId>> key(p.size());
  for (std::size_t v = 0; v < p.size(); ++v) key[v] = {morton(p[v]), static_cast<VertexId>(v)};
  std::sort(key.begin(), key.end());
  for (std::size_t i = 0; i < key.size(); ++i) new_of_old[key[i].second] = static_cast<VertexId>(i);
  return new_of_old;
}

// The finest mesh while the Decimator works on it: its origins in the caller's ids
// (construction numbers posts and triangles in the same sweep, so consecutive ids
// differ little) as zigzag LEB128 deltas, 3 to 4 bytes a triangle where the ids take 12,
// and its non-zero edge flags; the twins follow from the origins. A tile's finest mesh
// is otherwise held twice during decimation.
struct ParkedMesh {
  std::string origins;
  std::vector<std::pair<HalfEdgeId, std::uint8_t>> flags;
  std::size_t half_edges = 0;
};

ParkedMesh park(const Mesh& m) {
  ParkedMesh p;
  p.half_edges = m.num_half_edges();
  p.origins.reserve(p.half_edges + 64);
  auto put = [&](std::int64_t d) {
    std::uint64_t z = (static_cast<std::uint64_t>(d) << 1) ^ static_cast<std::uint64_t>(d >> 63);
    while (z >= 0x80) {
      p.origins.push_back(static_cast<char>(0x80 | (z & 0x7f)));
      z >>= 7;
    }
    p.origins.push_back(static_cast<char>(z));
  };
  std::int64_t prev = 0;
  for (HalfEdgeId h = 0; h < p.half_edges; h += 3) {
    const std::int64_t a = m.origin(h), b = m.origin(h + 1), c = m.origin(h + 2);
    put(a - prev);
    put(b - a);
    put(c - a);
    prev = a;
  }
  for (HalfEdgeId h = 0; h < p.half_edges; ++h)
    if (m.flags(h) != 0) p.flags.push_back({h, m.flags(h)});
  return p;
}

// The parked mesh with its vertices renumbered by new_of_old (empty: as they are), twins
// rebuilt.
Mesh unpark(const ParkedMesh& p, std::span<const VertexId> new_of_old) {
  Mesh m;
  auto& o = m.origin_array();
  o.resize(p.half_edges);
  std::size_t at = 0;
  auto get = [&] {
    std::uint64_t z = 0;
    for (int shift = 0;; shift += 7) {
      const auto byte = static_cast<std::uint8_t>(p.origins[at++]);
      z |= static_cast<std::uint64_t>(byte & 0x7f) << shift;
      if (!(byte & 0x80)) break;
    }
    return static_cast<std::int64_t>(z >> 1) ^ -static_cast<std::int64_t>(z & 1);
  };
  auto id = [&](std::int64_t v) {
    return new_of_old.empty() ? static_cast<VertexId>(v) : new_of_old[static_cast<std::size_t>(v)];
  };
  std::int64_t prev = 0;
  for (std::size_t h = 0; h < p.half_edges; h += 3) {
    const std::int64_t a = prev + get();
    o[h] = id(a);
    o[h + 1] = id(a + get());
    o[h + 2] = id(a + get());
    prev = a;
  }
  m.flag_array().assign(p.half_edges, 0);
  for (const auto& [h, f] : p.flags) m.flag_array()[h] = f;
  m.twin_array().assign(p.half_edges, kNone);
  m.build_twins();
  return m;
}

template <class T>
void hash_array(Hash64& h, std::span<const T> a) {
  h.add_u64(a.size());
  h.add(a.data(), a.size() * sizeof(T));
}

// Everything the first level reads (see LevelCheckpoint); never 0.
std::uint64_t first_level_key(const TNModel& model, std::span<const std::uint8_t> locked,
                              std::span<const VertexId> force0, double eps, double delta, std::size_t target) {
  Hash64 h;
  h.add("tnm first-level checkpoint 2");
  hash_array(h, model.points.points());
  const Mesh& mesh = model.finest().mesh;
  hash_array(h, mesh.origins());
  hash_array(h, mesh.twins());
  hash_array(h, mesh.all_flags());
  h.add_u64(model.finest().chains.size());
  for (const LinkChains& c : model.finest().chains) {
    h.add_u64(c.num_links());
    for (LinkId l = 0; l < c.num_links(); ++l) hash_array(h, c.chain(l));
  }
  h.add_u64(static_cast<std::uint64_t>(model.lattice.cols));
  h.add_u64(static_cast<std::uint64_t>(model.lattice.rows));
  hash_array(h, std::span<const VertexId>(model.lattice.vertex));
  hash_array(h, locked);
  hash_array(h, force0);
  h.add_double(eps);
  h.add_double(delta);
  h.add_u64(target);
  return std::max<std::uint64_t>(h.value(), 1);
}

}  // namespace

std::vector<LevelStats> build_levels(TNModel& model, const LevelsSection& levels,
                                     std::span<const std::uint32_t> remove_at, std::vector<Vec3>* vetoed,
                                     LevelCheckpoint* checkpoint) {
  validate(model, levels);
  if (!remove_at.empty() && remove_at.size() != model.points.size())
    throw RuntimeError(fmt::format("decimate: remove_at has {} entries for {} points", remove_at.size(),
                                   model.points.size()));
  const std::size_t count = std::max(levels.tolerances.size(), levels.target_percent.size());
  const bool by_percent = !levels.target_percent.empty();
  const std::size_t n = model.points.size();

  // Decimate in spatial order (the final progressive order is made at the end).
  std::vector<VertexId> spatial = spatial_order(model.points.points());  // spatial[input id]
  // The finest mesh stays in the model when a raster's first level starts from the bulk
  // coarsening of its grid (lattice_start) or from a checkpoint. Otherwise the Decimator
  // takes it over, and it is parked meanwhile (in input ids, where it packs best).
  const bool bulk_start = !model.lattice.empty() && count > 0 && !by_percent && levels.tolerances[0] > 0;
  std::optional<ParkedMesh> parked;
  bool parked_in_input_ids = false;
  if (!bulk_start) {
    parked = park(model.finest().mesh);
    parked_in_input_ids = true;
  }
  model.permute_vertices(spatial);

  // Nodes, tile corners, bridge vertices and locked vertices are never removed;
  // scheduled border vertices (remove_at) are kept from ordinary collapses and removed
  // at their step (ascending vertex id, i.e. spatial order, within a step). A node,
  // corner or bridge vertex is never scheduled, whatever remove_at says.
  std::vector<std::uint8_t> locked(n, 0);
  std::vector<std::vector<VertexId>> force(count);
  {
    std::vector<std::uint8_t> hard(n, 0);
    for (std::size_t v = 0; v < n; ++v) {
      const std::uint8_t f = model.points.flags(static_cast<VertexId>(v));
      if (f & (kPointNode | kPointCorner)) hard[v] = 1;
      if (f & kPointLocked) locked[v] = 1;
    }
    for (const auto& net : model.networks)
      for (const auto& node : net.nodes)
        if (node.vertex != kNone && node.vertex < n) hard[node.vertex] = 1;
    for (const auto& b : model.bridges)
      if (b.vertex != kNone && b.vertex < n) hard[b.vertex] = 1;
    for (std::size_t input = 0; input < remove_at.size(); ++input) {
      const VertexId v = spatial[input];
      if (remove_at[input] == kNone || hard[v]) continue;
      locked[v] = 1;
      if (remove_at[input] < count) force[remove_at[input]].push_back(v);
    }
    for (std::size_t v = 0; v < n; ++v)
      if (hard[v]) locked[v] = 1;
    for (auto& f : force) std::sort(f.begin(), f.end());
  }

  // removed_at[v]: index (fine to coarse) of the first built level without v.
  constexpr std::uint8_t kKept = 0xff;
  std::vector<std::uint8_t> removed_at(n, kKept);
  std::vector<Level> built;
  std::vector<LevelStats> stats;
  // Points never used by the finest mesh are not removed by any level: they stay in
  // the finest group, so level_sizes().back() == size().
  std::vector<std::uint8_t> in_finest(n, 0);
  for (const VertexId v : model.finest().mesh.origins()) in_finest[v] = 1;
  {  // the Decimator (the largest arrays of a tile) is gone before the points are permuted
    std::uint64_t key = 0;
    const auto finest_vertices =
        static_cast<std::size_t>(std::count(in_finest.begin(), in_finest.end(), std::uint8_t{1}));
    // Step k's tolerances and vertex target.
    auto step = [&](std::size_t k, double* eps, double* delta, std::size_t* target) {
      *eps = *delta = kInf;
      *target = 0;
      if (by_percent) {
        *target = static_cast<std::size_t>(std::llround(levels.target_percent[k] / 100.0 * finest_vertices));
        *target = std::max<std::size_t>(*target, 1);
        if (!levels.horizontal.empty()) *delta = levels.horizontal[k];
      } else {
        *eps = levels.tolerances[k];
        *delta = levels.horizontal.empty() ? 4 * *eps : levels.horizontal[k];
      }
    };
    if (checkpoint && count > 0) {
      double eps, delta;
      std::size_t target;
      step(0, &eps, &delta, &target);
      key = first_level_key(model, locked, force[0], eps, delta, target);
      checkpoint->resumed = checkpoint->key == key;
      if (!checkpoint->resumed) checkpoint->key = 0;
    }
    const bool resumed = checkpoint && checkpoint->resumed;
    LatticeStart start;
    if (bulk_start && !resumed) {
      const Timer bulk_timer;
      std::vector<std::uint8_t> keep(locked);
      for (const LinkChains& c : model.finest().chains)
        for (const VertexId v : c.vertices) keep[v] = 1;
      start = lattice_start(model.finest().mesh, model.points.points(), model.lattice, keep,
                            kBulkShare * levels.tolerances[0], levels.tolerances[0]);
      spdlog::debug("decimate: bulk start removed {} of {} vertices in {:.3f} s", start.removed,
                    finest_vertices, bulk_timer.seconds());
    }
    model.lattice = LatticeVertices{};
    const double min_len2 = shortest_edge2(model.finest().mesh.origins(), model.points.points());
    Mesh surface;  // the Decimator's: the bulk start's, the finest (taken over), or none (resumed)
    if (start.removed > 0) {
      surface = std::move(start.mesh);
    } else if (!resumed || parked) {
      if (!parked) parked = park(model.finest().mesh);
      surface = std::move(model.levels.back().mesh);
      model.levels.back().mesh = Mesh{};
    }
    Decimator dec(std::move(surface), model.points.points(), model.finest().chains, std::move(locked), min_len2);
    if (start.removed > 0) {
      dec.set_samples(start.samples, start.counts);
      start = LatticeStart{};
    }

    double prev_tolerance = 0, prev_horizontal = 0;
    for (std::size_t k = 0; k < count; ++k) {
      Timer timer;
      double eps, delta;
      std::size_t target;
      step(k, &eps, &delta, &target);
      LevelOutcome res;
      Level level;
      if (k == 0 && resumed) {
        dec.restore(checkpoint->state);
        res.collapses = checkpoint->collapses;
        res.flips = checkpoint->flips;
        res.max_error = checkpoint->max_error;
        res.rmse = checkpoint->rmse;
        res.max_link_offset = checkpoint->max_link_offset;
        res.vetoed = checkpoint->vetoed;
        const DecimatorState& st = checkpoint->state;
        level.mesh.origin_array() = st.origins;
        level.mesh.twin_array() = st.twins;
        level.mesh.flag_array() = st.flags;
      } else {
        const std::size_t bulk = k == 0 ? finest_vertices - dec.live_vertices() : 0;
        res = dec.run_level(eps, delta, target, force[k]);
        res.collapses += bulk;
        level.mesh = dec.compact_mesh();
        if (k == 0 && checkpoint) {
          checkpoint->key = key;
          checkpoint->state = dec.state();
          checkpoint->max_error = res.max_error;
          checkpoint->rmse = res.rmse;
          checkpoint->max_link_offset = res.max_link_offset;
          checkpoint->collapses = res.collapses;
          checkpoint->flips = res.flips;
          checkpoint->vetoed = res.vetoed;
        }
      }
      if (vetoed)
        for (const VertexId v : res.vetoed) {
          const Vec3& p = model.points.points()[v];
          spdlog::debug(
              "decimate: level eps {}: border point ({}, {}) vetoed (no star triangulation within eps)", eps,
              p.x, p.y);
          vetoed->push_back(p);
        }
      level.max_error = res.max_error;
      level.rmse = res.rmse;
      if (by_percent) {
        // The certified tolerances are what was reached (kept non-decreasing).
        level.tolerance = std::max(prev_tolerance, res.max_error);
        level.horizontal = std::isfinite(delta) ? delta : std::max(prev_horizontal, res.max_link_offset);
      } else {
        level.tolerance = eps;
        level.horizontal = delta;
      }
      prev_tolerance = level.tolerance;
      prev_horizontal = level.horizontal;
      level.chains = dec.chains();
      for (std::size_t v = 0; v < n; ++v)
        if (removed_at[v] == kKept && !dec.alive(static_cast<VertexId>(v)))
          removed_at[v] = static_cast<std::uint8_t>(k);
      LevelStats st;
      st.tolerance = level.tolerance;
      st.vertices = dec.live_vertices();
      st.triangles = level.mesh.num_triangles();
      st.collapses = res.collapses;
      st.seconds = timer.seconds();
      spdlog::debug(
          "decimate: level eps {} -> {} vertices, {} triangles, {} collapses, {} flips, max error {:.4f}, "
          "{:.3f} s",
          level.tolerance, st.vertices, st.triangles, st.collapses, res.flips, res.max_error, st.seconds);
      built.push_back(std::move(level));
      stats.push_back(st);
    }
  }

  if (parked) model.levels.back().mesh = unpark(*parked, parked_in_input_ids ? std::span<const VertexId>(spatial)
                                                                           : std::span<const VertexId>{});
  Level finest = std::move(model.levels.back());
  model.levels.clear();
  for (std::size_t k = count; k-- > 0;) model.levels.push_back(std::move(built[k]));
  model.levels.push_back(std::move(finest));
  std::reverse(stats.begin(), stats.end());

  // Progressive order: level 0's vertices first, then those level 1 adds, ... (by input
  // id within a group, as the caller numbered them: the finest level keeps the input's
  // memory order). removed_at k (fine to coarse) means present from level count - k.
  std::vector<std::uint8_t> first(n);  // count <= 254 (validate)
  std::vector<std::uint32_t> group(count + 2, 0);
  for (std::size_t v = 0; v < n; ++v) {
    first[v] = static_cast<std::uint8_t>(!in_finest[v]            ? count
                                         : removed_at[v] == kKept ? 0
                                                                  : count - removed_at[v]);
    ++group[first[v] + 1];
  }
  for (std::size_t g = 1; g < group.size(); ++g) group[g] += group[g - 1];
  std::vector<std::uint32_t> sizes(group.begin() + 1, group.end());
  std::vector<VertexId> new_of_old(n);  // from the spatial ids
  for (std::size_t input = 0; input < n; ++input) {
    const VertexId v = spatial[input];
    new_of_old[v] = group[first[v]]++;
  }
  // The permutation copies the points: what is no longer needed goes first.
  std::vector<VertexId>().swap(spatial);
  std::vector<std::uint8_t>().swap(first);
  std::vector<std::uint8_t>().swap(removed_at);
  std::vector<std::uint8_t>().swap(in_finest);
  model.permute_vertices(new_of_old);
  model.points.set_level_sizes(std::move(sizes));
  return stats;
}

}  // namespace tnm
