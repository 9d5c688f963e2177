#include "qa/border_match.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "partition/border_key.hpp"
#include "store/border_file.hpp"

namespace tnm {
namespace {

TilingScheme scheme_of(const ManifestTiling& t) {
  TilingScheme s;
  s.x0 = t.x0;
  s.y0 = t.y0;
  s.size_x = t.size_x;
  s.size_y = t.size_y;
  s.x_end = t.x_end;
  s.y_end = t.y_end;
  s.cols = t.cols;
  s.rows = t.rows;
  return s;
}

bool vertical(const std::string& name) { return !name.empty() && name[0] == 'V'; }

// Along the border, then by position (z last, so that equal positions are adjacent).
bool along_less(bool vert, const Vec3& a, const Vec3& b) {
  const double sa = vert ? a.y : a.x, sb = vert ? b.y : b.x;
  if (sa != sb) return sa < sb;
  return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
}
bool same_place(const Vec3& a, const Vec3& b) { return a.x == b.x && a.y == b.y; }

// Exact comparison of two sorted lists: one mismatch per position held by one list only
// and per position whose heights differ; and the first mismatch along the border.
struct Diff {
  std::uint64_t count = 0;
  std::optional<Vec3> first;
  std::string first_what;  // "only in 0_0", "heights differ: ..."
  std::string first_tile;
};
Diff compare(bool vert, const std::vector<Vec3>& a, const std::vector<Vec3>& b, const std::string& name_a,
             const std::string& name_b) {
  Diff d;
  std::size_t i = 0, j = 0;
  auto miss = [&](const Vec3& p, const std::string& tile, const std::string& what) {
    if (!d.first || along_less(vert, p, *d.first)) {
      d.first = p;
      d.first_tile = tile;
      d.first_what = what;
    }
    ++d.count;
  };
  while (i < a.size() || j < b.size()) {
    if (i < a.size() && j < b.size() && same_place(a[i], b[j])) {
      if (a[i].z != b[j].z)
        miss(a[i], name_a, fmt::format("z {:.6f} m in {}, {:.6f} m in {}", a[i].z, name_a, b[j].z, name_b));
      ++i;
      ++j;
    } else if (j == b.size() || (i < a.size() && along_less(vert, a[i], b[j]))) {
      miss(a[i], name_a, "only in " + name_a);
      ++i;
    } else {
      miss(b[j], name_b, "only in " + name_b);
      ++j;
    }
  }
  return d;
}

}  // namespace

BorderMatch::BorderMatch(const ManifestTiling& tiling, std::vector<ManifestBorder> borders)
    : tiling_(tiling), borders_(std::move(borders)) {}

void BorderMatch::add_tile(const TNModel& model, int col, int row) {
  const TilingScheme s = scheme_of(tiling_);
  const TileKey key{col, row};
  struct Line {
    std::string name;
    int side;
    bool vert;
    double at, lo, hi;
  };
  std::vector<Line> lines;
  for (const BorderKey& b : tile_borders(key)) {
    const auto [p, q] = border_segment(s, b);
    const bool vert = b.axis == BorderAxis::vertical;
    // The tile is east of (north of) its west (south) border: side 1 there, side 0 on
    // its east and north borders.
    const int side = vert ? (b.col == col ? 1 : 0) : (b.row == row ? 1 : 0);
    lines.push_back({b.name(), side, vert, vert ? p.x : p.y, vert ? p.y : p.x, vert ? q.y : q.x});
  }
  const std::string tile = key.name();
  const auto& P = model.points;
  for (const Line& ln : lines) {
    Entry& e = entries_[ln.name];
    e.has[ln.side] = true;
    e.side[ln.side].tile = tile;
    e.side[ln.side].levels.assign(model.levels.size(), {});
  }
  for (std::size_t k = 0; k < model.levels.size(); ++k) {
    std::vector<std::uint8_t> used(P.size(), 0);
    for (const VertexId v : model.levels[k].mesh.origins())
      if (v < used.size()) used[v] = 1;
    for (const Line& ln : lines) {
      auto& out = entries_[ln.name].side[ln.side].levels[k];
      for (VertexId v = 0; v < P.size(); ++v) {
        if (!used[v]) continue;
        const Vec3& p = P[v];
        const double c = ln.vert ? p.x : p.y, t = ln.vert ? p.y : p.x;
        if (c == ln.at && t >= ln.lo && t <= ln.hi) out.push_back(p);
      }
      std::sort(out.begin(), out.end(),
                [&](const Vec3& a, const Vec3& b) { return along_less(ln.vert, a, b); });
    }
  }
}

void BorderMatch::finish(const std::filesystem::path& store, QaReport& r) const {
  r.tiled = true;
  const TilingScheme s = scheme_of(tiling_);
  for (const ManifestBorder& mb : borders_) {
    QaBorder qb;
    qb.name = mb.name;
    const bool vert = vertical(mb.name);
    const auto it = entries_.find(mb.name);
    const Entry* e = it == entries_.end() ? nullptr : &it->second;
    for (int side = 0; side < 2; ++side)
      if (e && e->has[side]) qb.tiles.push_back(e->side[side].tile);
    // Which borders lie on the domain edge.
    int c = 0, rr = 0;
    char axis = 0;
    std::sscanf(mb.name.c_str(), "%c_%d_%d", &axis, &c, &rr);
    const bool edge = vert ? (c == 0 || c == s.cols) : (rr == 0 || rr == s.rows);
    if (e && e->has[0] && e->has[1]) {
      qb.compared = true;
      const Side &a = e->side[0], &b = e->side[1];
      const std::size_t nlev = std::min(a.levels.size(), b.levels.size());
      for (std::size_t k = 0; k < nlev; ++k) {
        const Diff d = compare(vert, a.levels[k], b.levels[k], a.tile, b.tile);
        qb.levels.push_back({static_cast<int>(k), a.levels[k].size(), b.levels[k].size(), d.count});
        if (d.count)
          r.findings.add(
              QaFinding::fail("border_match",
                              fmt::format("border {} level {}: tiles {} and {} differ in {} vertex(es) "
                                          "({} and {} on the line); first at ({:.3f}, {:.3f}): {}",
                                          mb.name, k, a.tile, b.tile, d.count, a.levels[k].size(),
                                          b.levels[k].size(), d.first->x, d.first->y, d.first_what))
                  .on_tile(d.first_tile)
                  .on_level(static_cast<int>(k))
                  .on_border(mb.name)
                  .at(d.first->x, d.first->y)
                  .with_value(static_cast<double>(d.count)));
      }
    } else {
      qb.note = edge               ? "domain edge (one tile)"
                : qb.tiles.empty() ? "no tile with data"
                                   : "the neighbour tile has no data";
      if (e)
        for (int side = 0; side < 2; ++side)
          if (e->has[side])
            for (std::size_t k = 0; k < e->side[side].levels.size(); ++k)
              qb.levels.push_back({static_cast<int>(k), side == 0 ? e->side[side].levels[k].size() : 0,
                                   side == 1 ? e->side[side].levels[k].size() : 0, 0});
    }
    // Each side's vertices on the line against the border file: at level k exactly the
    // file's points whose min_level <= k (its keep-set, TILING.md pass 4).
    if (e && (e->has[0] || e->has[1])) {
      BorderData bd;
      std::string error;
      try {
        bd = read_border(store / mb.file);
      } catch (const std::exception& ex) {
        error = ex.what();
      }
      if (!error.empty()) {
        r.findings.add(
            QaFinding::fail("border_file", fmt::format("border {}: {}", mb.name, error)).on_border(mb.name));
      } else {
        for (int side = 0; side < 2; ++side) {
          if (!e->has[side] || e->side[side].levels.empty()) continue;
          const Side& sd = e->side[side];
          std::uint64_t total = 0;
          std::optional<Diff> first;
          std::size_t first_level = 0;
          for (std::size_t k = 0; k < sd.levels.size(); ++k) {
            std::vector<Vec3> keep;
            for (std::size_t i = 0; i < bd.points.size(); ++i)
              if (bd.min_level[i] <= k) keep.push_back(bd.points[i]);
            std::sort(keep.begin(), keep.end(),
                      [&](const Vec3& a, const Vec3& b) { return along_less(vert, a, b); });
            const Diff d = compare(vert, sd.levels[k], keep, sd.tile, "the border file");
            total += d.count;
            if (d.count && !first) {
              first = d;
              first_level = k;
            }
          }
          qb.file_mismatches += total;
          if (first)
            r.findings.add(
                QaFinding::fail(
                    "border_file",
                    fmt::format("border {}: tile {} and {} (its keep-set per level) differ in {} "
                                "vertex(es) over all levels; first at level {} at ({:.3f}, {:.3f}): {}",
                                mb.name, sd.tile, mb.file, total, first_level, first->first->x,
                                first->first->y, first->first_what))
                    .on_tile(sd.tile)
                    .on_level(static_cast<int>(first_level))
                    .on_border(mb.name)
                    .at(first->first->x, first->first->y)
                    .with_value(static_cast<double>(total)));
        }
      }
    }
    r.borders.push_back(std::move(qb));
  }
}

}  // namespace tnm
