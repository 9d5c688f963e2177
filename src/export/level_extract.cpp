// extract_level: tiles -> LevelExtract, one tile at a time (see level_extract.hpp).
#include "export/level_extract.hpp"

#include <algorithm>
#include <bit>
#include <map>
#include <unordered_set>

#include "core/error.hpp"
#include "export/merge_level.hpp"
#include "export/network_selection.hpp"

namespace tnm {
namespace {

void check_chain_sets(const TNModel& model, std::size_t level, const std::string& where) {
  if (model.levels[level].chains.size() != model.networks.size())
    throw RuntimeError("export: " + where + "level " + std::to_string(level) + " has " +
                       std::to_string(model.levels[level].chains.size()) + " chain sets for " +
                       std::to_string(model.networks.size()) + " networks");
}

// "" if the two tiles have the same networks (names, classes, fields, in order), else
// what differs.
std::string network_schema_difference(const std::vector<ExtractNetwork>& a, const TNModel& b) {
  if (a.size() != b.networks.size())
    return std::to_string(b.networks.size()) + " networks instead of " + std::to_string(a.size());
  for (std::size_t n = 0; n < a.size(); ++n) {
    const ExtractNetwork& x = a[n];
    const CurveNetwork& y = b.networks[n];
    if (x.name != y.name)
      return "network " + std::to_string(n) + " is '" + y.name + "' instead of '" + x.name + "'";
    if (x.cls != y.cls)
      return "network " + x.name + " has class " + to_string(y.cls) + " instead of " + to_string(x.cls);
    if (x.fields != y.fields) return "network " + x.name + " has other attribute fields";
  }
  return {};
}

struct PairHash {
  std::size_t operator()(std::uint64_t v) const {
    return std::hash<std::uint64_t>()(v * 0x9E3779B97F4A7C15ull);
  }
};
std::uint64_t edge_key(VertexId a, VertexId b) {
  if (a > b) std::swap(a, b);
  return (std::uint64_t{a} << 32) | b;
}

// One tile's contribution. `all` holds every network of the store (schema from the
// first tile); `selected` indexes into it.
class TileExtractor {
 public:
  TileExtractor(const TNModel& m, std::uint32_t tile, const ExtractOptions& opt)
      : m_(m), tile_(tile), opt_(opt), lv_(m.levels[opt.level]) {}

  // Whole-triangle mode: which vertices and edges the kept triangles have.
  void set_kept(const std::vector<std::uint8_t>& fate) {
    kept_vertex_.assign(m_.points.size(), 0);
    for (TriangleId t = 0; t < fate.size(); ++t) {
      if (!fate[t]) continue;
      for (int i = 0; i < 3; ++i) {
        kept_vertex_[lv_.mesh.vertex(t, i)] = 1;
        kept_edge_.insert(edge_key(lv_.mesh.vertex(t, i), lv_.mesh.vertex(t, (i + 1) % 3)));
      }
    }
  }

  bool vertex_kept(VertexId v) const {
    if (!opt_.aoi) return true;
    if (v == kNone || v >= m_.points.size()) return false;
    if (opt_.mode == ClipMode::whole_triangles) return kept_vertex_[v] != 0;
    return opt_.aoi->contains(m_.points[v].xy());
  }

  void network(std::size_t n, ExtractNetwork& out) {
    const CurveNetwork& net = m_.networks[n];
    const LinkChains& chains = lv_.chains[n];
    aoi_nodes_.clear();
    next_aoi_id_ = static_cast<NodeId>(net.nodes.size());
    new_nodes_.clear();
    for (const Node& node : net.nodes) {
      if (!vertex_kept(node.vertex)) continue;
      ExtractNode e;
      e.tile = tile_;
      e.id = node.id;
      e.kind = node.kind;
      e.has_position = node.vertex != kNone && node.vertex < m_.points.size();
      if (e.has_position) e.position = m_.points[node.vertex];
      e.has_own_z = node.has_own_z;
      e.own_z = node.own_z;
      out.nodes.push_back(e);
    }
    std::vector<Vec3> pts;
    for (std::size_t l = 0; l < net.links.size(); ++l) {
      const Link& link = net.links[l];
      const auto chain = chains.chain(static_cast<LinkId>(l));
      ExtractLink base;
      base.tile = tile_;
      base.id = link.id;
      base.from = link.from;
      base.to = link.to;
      base.feature = link.feature;
      base.part = link.part;
      base.values = link.values;
      if (chain.size() < 2) {
        // No geometry: kept (as the unclipped exports do) only without an AOI.
        if (!opt_.aoi) out.links.push_back(std::move(base));
        continue;
      }
      pts.clear();
      for (VertexId v : chain) pts.push_back(m_.points[v]);
      if (!opt_.aoi) {
        base.points = pts;
        lift_ends(net, base, true, true);
        out.links.push_back(std::move(base));
      } else if (opt_.mode == ClipMode::exact) {
        for (auto& part : clip_polyline(pts, *opt_.aoi)) {
          ExtractLink e = base;
          e.points = std::move(part.points);
          if (!part.from_start) e.from = aoi_node(e.points.front());
          if (!part.to_end) e.to = aoi_node(e.points.back());
          lift_ends(net, e, part.from_start, part.to_end);
          out.links.push_back(std::move(e));
        }
      } else {
        // Runs of chain edges that are edges of kept triangles.
        std::size_t i = 0;
        while (i + 1 < chain.size()) {
          if (!kept_edge_.count(edge_key(chain[i], chain[i + 1]))) {
            ++i;
            continue;
          }
          std::size_t j = i + 1;
          while (j + 1 < chain.size() && kept_edge_.count(edge_key(chain[j], chain[j + 1]))) ++j;
          ExtractLink e = base;
          e.points.assign(pts.begin() + static_cast<std::ptrdiff_t>(i),
                          pts.begin() + static_cast<std::ptrdiff_t>(j + 1));
          const bool from_start = i == 0, to_end = j + 1 == chain.size();
          if (!from_start) e.from = aoi_node(e.points.front());
          if (!to_end) e.to = aoi_node(e.points.back());
          lift_ends(net, e, from_start, to_end);
          out.links.push_back(std::move(e));
          i = j;
        }
      }
    }
    out.nodes.insert(out.nodes.end(), new_nodes_.begin(), new_nodes_.end());
  }

  void bridges(const std::vector<std::size_t>& nets, std::vector<ExtractBridge>& out) const {
    const auto selected = [&](std::uint32_t n) {
      return std::find(nets.begin(), nets.end(), n) != nets.end();
    };
    const auto name = [&](std::uint32_t n) -> std::optional<std::string> {
      if (n < m_.networks.size()) return m_.networks[n].name;
      return std::nullopt;
    };
    for (const Bridge& b : m_.bridges) {
      if (!selected(b.upper_network) && !selected(b.lower_network)) continue;
      if (opt_.aoi && !vertex_kept(b.vertex)) continue;
      ExtractBridge e;
      e.tile = tile_;
      e.upper_network = name(b.upper_network);
      e.lower_network = name(b.lower_network);
      e.upper_node = b.upper_node;
      e.lower_node = b.lower_node;
      e.has_position = b.vertex != kNone && b.vertex < m_.points.size();
      if (e.has_position) e.xy = m_.points[b.vertex].xy();
      e.deck_z = b.deck_z;
      e.water_z = b.water_z;
      out.push_back(std::move(e));
    }
  }

 private:
  // A chain's end at a node with its own z (a bridge deck) lifts the line there.
  void lift_ends(const CurveNetwork& net, ExtractLink& e, bool first, bool last) const {
    const auto own = [&](NodeId node) -> const Node* {
      if (node != kNone && node < net.nodes.size() && net.nodes[node].has_own_z) return &net.nodes[node];
      return nullptr;
    };
    if (first)
      if (const Node* n = own(e.from)) e.points.front().z = n->own_z;
    if (last)
      if (const Node* n = own(e.to)) e.points.back().z = n->own_z;
  }

  NodeId aoi_node(const Vec3& p) {
    const std::array<std::uint64_t, 2> key = {std::bit_cast<std::uint64_t>(p.x),
                                              std::bit_cast<std::uint64_t>(p.y)};
    const auto [it, fresh] = aoi_nodes_.try_emplace(key, next_aoi_id_);
    if (fresh) {
      ExtractNode e;
      e.tile = tile_;
      e.id = next_aoi_id_++;
      e.kind = NodeKind::aoi;
      e.has_position = true;
      e.position = p;
      new_nodes_.push_back(e);
    }
    return it->second;
  }

  const TNModel& m_;
  std::uint32_t tile_;
  const ExtractOptions& opt_;
  const Level& lv_;
  std::vector<std::uint8_t> kept_vertex_;
  std::unordered_set<std::uint64_t, PairHash> kept_edge_;
  std::map<std::array<std::uint64_t, 2>, NodeId> aoi_nodes_;
  NodeId next_aoi_id_ = 0;
  std::vector<ExtractNode> new_nodes_;
};

}  // namespace

LevelExtract extract_level(const ExportTiles& tiles, const ExtractOptions& opt) {
  if (tiles.size() == 0) throw ConfigError("export: no tiles to export");
  LevelExtract x;
  x.level = opt.level;
  x.tiled = true;
  x.tiles = tiles.names;
  SurfaceWelder welder(opt.level);
  std::vector<std::size_t> nets;
  tiles.for_each([&](std::size_t i, const TNModel& m) {
    const std::string& name = tiles.names[i];
    if (opt.level >= m.levels.size())
      throw ConfigError("export: tile " + name + ": level " + std::to_string(opt.level) +
                        " does not exist (the tile has " + std::to_string(m.levels.size()) + " levels" +
                        (m.levels.empty() ? std::string() : ", 0.." + std::to_string(m.levels.size() - 1)) +
                        ")");
    check_chain_sets(m, opt.level, "tile " + name + ": ");
    const std::vector<std::size_t> sel = select_networks(m, opt.networks);
    if (i == 0) {
      x.crs_wkt = m.crs_wkt;
      nets = sel;
      for (const CurveNetwork& net : m.networks)
        x.networks.push_back({net.name, net.cls, net.fields, {}, {}});
    } else {
      if (m.crs_wkt != x.crs_wkt)
        throw RuntimeError("export: tile " + name + " has a different CRS than tile " + tiles.names[0] +
                           " (a store's tiles share one working CRS)");
      if (const std::string diff = network_schema_difference(x.networks, m); !diff.empty())
        throw RuntimeError("export: tile " + name + ": its networks differ from tile " + tiles.names[0] +
                           "'s (" + diff + ")");
    }
    x.tolerance = std::max(x.tolerance, m.levels[opt.level].tolerance);
    TileExtractor te(m, static_cast<std::uint32_t>(i), opt);
    if (opt.surface || (opt.aoi && opt.mode == ClipMode::whole_triangles)) {
      if (!opt.aoi) {
        welder.add(m, name);
      } else {
        ClippedSurface c = clip_surface(level_surface(m, opt.level), *opt.aoi, opt.mode);
        if (opt.mode == ClipMode::whole_triangles) te.set_kept(c.fate);
        if (opt.surface) welder.add(c.surface);
      }
    }
    for (std::size_t n : nets) te.network(n, x.networks[n]);
    te.bridges(nets, x.bridges);
  });
  // Only the selected networks stay.
  std::vector<ExtractNetwork> kept;
  for (std::size_t n : nets) kept.push_back(std::move(x.networks[n]));
  x.networks = std::move(kept);
  x.welded = welder.welded();
  x.surface = welder.take();
  x.surface.level = static_cast<int>(opt.level);
  return x;
}

LevelExtract extract_level(const TNModel& model, const ExtractOptions& opt) {
  // Without an AOI the surface is level_surface's (no weld inside one model).
  ExtractOptions o = opt;
  const bool plain = !opt.aoi && opt.surface;
  if (plain) o.surface = false;
  LevelExtract x = extract_level(tiles_from_models({&model}, {""}), o);
  x.tiled = false;
  if (plain) x.surface = level_surface(model, opt.level);
  return x;
}

}  // namespace tnm
