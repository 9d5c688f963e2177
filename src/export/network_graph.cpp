// build_network_graph and its GraphML / GeoJSON writers.
#include "export/network_graph.hpp"

#include <bit>
#include <cmath>
#include <map>

#include "core/error.hpp"
#include "export/output_file.hpp"
#include "export/reproject.hpp"
#include "export/text_format.hpp"

namespace tnm {
namespace {

// Key of a node: (tile, id) -> graph node, per network.
std::uint64_t tile_node_key(std::uint32_t tile, NodeId id) { return (std::uint64_t{tile} << 32) | id; }

double horizontal_length(const std::vector<Vec3>& p) {
  double len = 0;
  for (std::size_t i = 1; i < p.size(); ++i) len += std::hypot(p[i].x - p[i - 1].x, p[i].y - p[i - 1].y);
  return len;
}

std::string tiles_of(const NetworkGraph&, const LevelExtract& x,
                     const std::vector<std::vector<std::uint32_t>>& members, std::size_t n,
                     std::uint32_t network) {
  std::string s;
  for (std::uint32_t k : members[n]) {
    const ExtractNode& node = x.networks[network].nodes[k];
    if (!s.empty()) s += ' ';
    if (x.tiled) s += x.tiles.at(node.tile) + ":";
    s += std::to_string(node.id);
  }
  return s;
}

// For each graph node, the extract nodes merged into it (in extract order).
std::vector<std::vector<std::uint32_t>> node_members(const NetworkGraph& g, const LevelExtract& x) {
  // Recomputed from positions exactly as build_network_graph merges them.
  std::vector<std::vector<std::uint32_t>> m(g.nodes.size());
  std::map<std::tuple<std::uint32_t, std::uint64_t, std::uint64_t>, std::uint32_t> at;
  for (std::uint32_t i = 0; i < g.nodes.size(); ++i) {
    const GraphNode& gn = g.nodes[i];
    const ExtractNode& rep = x.networks[gn.network].nodes[gn.node];
    if (rep.has_position)
      at[{gn.network, std::bit_cast<std::uint64_t>(rep.position.x),
          std::bit_cast<std::uint64_t>(rep.position.y)}] = i;
    else
      m[i].push_back(gn.node);
  }
  for (std::uint32_t n = 0; n < x.networks.size(); ++n)
    for (std::uint32_t k = 0; k < x.networks[n].nodes.size(); ++k) {
      const ExtractNode& node = x.networks[n].nodes[k];
      if (!node.has_position) continue;
      const auto it = at.find(
          {n, std::bit_cast<std::uint64_t>(node.position.x), std::bit_cast<std::uint64_t>(node.position.y)});
      if (it != at.end()) m[it->second].push_back(k);
    }
  return m;
}

std::string edge_ids(const std::vector<std::uint32_t>& v) {
  std::string s;
  for (std::uint32_t e : v) s += (s.empty() ? "e" : " e") + std::to_string(e);
  return s;
}

}  // namespace

NetworkGraph build_network_graph(const LevelExtract& x) {
  NetworkGraph g;
  for (std::uint32_t n = 0; n < x.networks.size(); ++n) {
    const ExtractNetwork& net = x.networks[n];
    std::map<std::pair<std::uint64_t, std::uint64_t>, std::uint32_t> by_position;
    std::map<std::uint64_t, std::uint32_t> by_tile_node;
    for (std::uint32_t k = 0; k < net.nodes.size(); ++k) {
      const ExtractNode& node = net.nodes[k];
      std::uint32_t id;
      if (node.has_position) {
        const std::pair key{std::bit_cast<std::uint64_t>(node.position.x),
                            std::bit_cast<std::uint64_t>(node.position.y)};
        const auto [it, fresh] = by_position.try_emplace(key, static_cast<std::uint32_t>(g.nodes.size()));
        id = it->second;
        if (fresh) {
          g.nodes.push_back({n, k, node.kind, 1});
        } else {
          GraphNode& gn = g.nodes[id];
          ++gn.copies;
          ++g.merged;
          // A border copy says least about the node: any other kind wins.
          if (gn.kind == NodeKind::border && node.kind != NodeKind::border) gn.kind = node.kind;
        }
      } else {
        id = static_cast<std::uint32_t>(g.nodes.size());
        g.nodes.push_back({n, k, node.kind, 1});
      }
      by_tile_node[tile_node_key(node.tile, node.id)] = id;
    }
    const std::size_t first_edge = g.edges.size();
    for (std::uint32_t l = 0; l < net.links.size(); ++l) {
      const ExtractLink& link = net.links[l];
      const auto find = [&](NodeId id) -> std::uint32_t {
        const auto it = by_tile_node.find(tile_node_key(link.tile, id));
        if (it == by_tile_node.end())
          throw RuntimeError("export graph: network " + net.name +
                             (x.tiled ? " tile " + x.tiles.at(link.tile) : "") + ": link " +
                             std::to_string(link.id) + " refers to node " + std::to_string(id) +
                             ", which the export does not have");
        return it->second;
      };
      GraphEdge e;
      e.network = n;
      e.link = l;
      e.source = find(link.from);
      e.target = find(link.to);
      e.length = horizontal_length(link.points);
      e.directed = net.cls == NetworkClass::river;
      if (e.directed && link.points.size() >= 2 && link.points.back().z > link.points.front().z) {
        std::swap(e.source, e.target);
        e.reversed = true;
      }
      g.edges.push_back(std::move(e));
    }
    if (net.cls == NetworkClass::river) {
      std::multimap<std::uint32_t, std::uint32_t> out_of, into;
      for (std::size_t e = first_edge; e < g.edges.size(); ++e) {
        out_of.emplace(g.edges[e].source, static_cast<std::uint32_t>(e));
        into.emplace(g.edges[e].target, static_cast<std::uint32_t>(e));
      }
      for (std::size_t e = first_edge; e < g.edges.size(); ++e) {
        GraphEdge& ge = g.edges[e];
        for (auto [it, end] = into.equal_range(ge.source); it != end; ++it)
          if (it->second != e) ge.upstream.push_back(it->second);
        for (auto [it, end] = out_of.equal_range(ge.target); it != end; ++it)
          if (it->second != e) ge.downstream.push_back(it->second);
      }
    }
  }
  return g;
}

void write_graphml(const NetworkGraph& g, const LevelExtract& x, const std::filesystem::path& out) {
  const auto members = node_members(g, x);
  OutputFile f(out);
  std::string b;
  const auto flush = [&](bool force) { drain(f, b, force); };
  b += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<graphml xmlns=\"http://graphml.graphdrawing.org/xmlns\" "
       "xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:schemaLocation=\"http://graphml.graphdrawing.org/xmlns "
       "http://graphml.graphdrawing.org/xmlns/1.0/graphml.xsd\">\n";
  b += "  <desc>tnm network graph, level " + std::to_string(x.level) + "; CRS: ";
  append_xml_escaped(b,
                     epsg_code_of(x.crs_wkt).empty() ? std::string("see crs key") : epsg_code_of(x.crs_wkt));
  b += "</desc>\n";
  const char* keys[][4] = {
      {"n_network", "node", "network", "string"},
      {"n_kind", "node", "kind", "string"},
      {"n_x", "node", "x", "double"},
      {"n_y", "node", "y", "double"},
      {"n_z", "node", "z", "double"},
      {"n_tiles", "node", "tiles", "string"},
      {"e_network", "edge", "network", "string"},
      {"e_tile", "edge", "tile", "string"},
      {"e_link_id", "edge", "link_id", "long"},
      {"e_from_node", "edge", "from_node", "long"},
      {"e_to_node", "edge", "to_node", "long"},
      {"e_length", "edge", "length", "double"},
      {"e_flow", "edge", "flow", "string"},
      {"e_upstream", "edge", "upstream", "string"},
      {"e_downstream", "edge", "downstream", "string"},
      {"g_crs", "graph", "crs", "string"},
  };
  for (const auto& k : keys)
    b += std::string("  <key id=\"") + k[0] + "\" for=\"" + k[1] + "\" attr.name=\"" + k[2] +
         "\" attr.type=\"" + k[3] + "\"/>\n";
  b += "  <graph id=\"tnm\" edgedefault=\"directed\">\n";
  b += "    <data key=\"g_crs\">";
  append_xml_escaped(b, x.crs_wkt);
  b += "</data>\n";
  const auto data = [&](const char* key, const std::string& v) {
    b += std::string("<data key=\"") + key + "\">";
    append_xml_escaped(b, v);
    b += "</data>";
  };
  for (std::size_t i = 0; i < g.nodes.size(); ++i) {
    const GraphNode& n = g.nodes[i];
    const ExtractNode& rep = x.networks[n.network].nodes[n.node];
    b += "    <node id=\"n" + std::to_string(i) + "\">";
    data("n_network", x.networks[n.network].name);
    data("n_kind", to_string(n.kind));
    if (rep.has_position) {
      data("n_x", format_double(rep.position.x));
      data("n_y", format_double(rep.position.y));
      data("n_z", format_double(rep.z()));
    }
    data("n_tiles", tiles_of(g, x, members, i, n.network));
    b += "</node>\n";
    flush(false);
  }
  for (std::size_t i = 0; i < g.edges.size(); ++i) {
    const GraphEdge& e = g.edges[i];
    const ExtractLink& l = x.networks[e.network].links[e.link];
    b += "    <edge id=\"e" + std::to_string(i) + "\" source=\"n" + std::to_string(e.source) +
         "\" target=\"n" + std::to_string(e.target) + "\"" + (e.directed ? "" : " directed=\"false\"") + ">";
    data("e_network", x.networks[e.network].name);
    if (x.tiled) data("e_tile", x.tiles.at(l.tile));
    data("e_link_id", std::to_string(l.id));
    if (l.from != kNone) data("e_from_node", std::to_string(l.from));
    if (l.to != kNone) data("e_to_node", std::to_string(l.to));
    data("e_length", format_double(e.length));
    data("e_flow", e.directed ? "downstream" : "none");
    if (e.directed) {
      data("e_upstream", edge_ids(e.upstream));
      data("e_downstream", edge_ids(e.downstream));
    }
    b += "</edge>\n";
    flush(false);
  }
  b += "  </graph>\n</graphml>\n";
  flush(true);
  f.commit();
}

void write_graph_geojson(const NetworkGraph& g, const LevelExtract& x, const std::filesystem::path& out) {
  const auto members = node_members(g, x);
  OutputFile f(out);
  std::string b;
  const auto flush = [&](bool force) { drain(f, b, force); };
  const auto ids = [&](const std::vector<std::uint32_t>& v) {
    b += '[';
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i) b += ',';
      b += "\"e";
      b += std::to_string(v[i]);
      b += '"';
    }
    b += ']';
  };
  b += "{\"type\":\"FeatureCollection\",\"name\":\"tnm network graph\"";
  append_geojson_crs(b, x.crs_wkt);
  b += ",\"features\":[\n";
  for (std::size_t i = 0; i < g.nodes.size(); ++i) {
    const GraphNode& n = g.nodes[i];
    const ExtractNode& rep = x.networks[n.network].nodes[n.node];
    if (i) b += ",\n";
    b += "{\"type\":\"Feature\",\"id\":\"n" + std::to_string(i) +
         "\",\"properties\":{\"element\":\"node\",\"network\":";
    append_json_string(b, x.networks[n.network].name);
    b += ",\"kind\":";
    append_json_string(b, to_string(n.kind));
    b += ",\"tiles\":";
    append_json_string(b, tiles_of(g, x, members, i, n.network));
    b += "},\"geometry\":";
    if (rep.has_position) {
      b += "{\"type\":\"Point\",\"coordinates\":";
      append_json_coord(b, {rep.position.x, rep.position.y, rep.z()});
      b += '}';
    } else {
      b += "null";
    }
    b += '}';
    flush(false);
  }
  for (std::size_t i = 0; i < g.edges.size(); ++i) {
    const GraphEdge& e = g.edges[i];
    const ExtractLink& l = x.networks[e.network].links[e.link];
    if (i || !g.nodes.empty()) b += ",\n";
    b += "{\"type\":\"Feature\",\"id\":\"e" + std::to_string(i) +
         "\",\"properties\":{\"element\":\"edge\",\"network\":";
    append_json_string(b, x.networks[e.network].name);
    b += ",\"source\":\"n" + std::to_string(e.source) + "\",\"target\":\"n" + std::to_string(e.target) + "\"";
    if (x.tiled) {
      b += ",\"tile\":";
      append_json_string(b, x.tiles.at(l.tile));
    }
    b += ",\"link_id\":" + std::to_string(l.id);
    b += ",\"from_node\":" + (l.from == kNone ? std::string("null") : std::to_string(l.from));
    b += ",\"to_node\":" + (l.to == kNone ? std::string("null") : std::to_string(l.to));
    b += ",\"length\":";
    append_double(b, e.length);
    b += std::string(",\"flow\":\"") + (e.directed ? "downstream" : "none") + "\"";
    if (e.directed) {
      b += ",\"upstream\":";
      ids(e.upstream);
      b += ",\"downstream\":";
      ids(e.downstream);
    }
    b += "},\"geometry\":";
    append_json_line(b, l.points, e.reversed);
    b += '}';
    flush(false);
  }
  b += "\n]}\n";
  flush(true);
  f.commit();
}

}  // namespace tnm
