#pragma once
// NetworkGraph: the topology of the networks of a LevelExtract alone, for graph tools:
// one graph node per node position, one edge per link (part).
//
// Node identity: nodes of one network at bit-identical x, y are one graph node. Tiles
// share exactly their border nodes (a link cut at a tile border ends in a `border` node
// in each tile, at the same stored coordinates), so a multi-tile store gives
//   graph nodes = sum over tiles of the nodes - (copies of shared nodes - 1 each),
//   graph edges = sum over tiles of the links
// (the manifest's summary counts nodes and links per tile). A cut link stays two edges
// joined at the border node, so paths through the graph cross tiles. Nodes without a
// vertex are graph nodes of their own.
//
// Rivers are directed downstream: an edge runs from its higher end to its lower end
// (by the z of the link's first and last points; equal heights keep the stored
// from -> to), and lists the river edges flowing into its source (upstream) and out
// of its target (downstream). Other networks' edges keep from -> to and are undirected.
#include <filesystem>
#include <string>
#include <vector>

#include "export/level_extract.hpp"

namespace tnm {

struct GraphNode {
  std::uint32_t network = 0;  // index into LevelExtract::networks
  std::uint32_t node = 0;     // representative: index into that network's nodes
  NodeKind kind = NodeKind::end;
  std::uint32_t copies = 1;  // tile nodes merged into this one
};

struct GraphEdge {
  std::uint32_t network = 0;
  std::uint32_t link = 0;                           // index into that network's links
  std::uint32_t source = 0, target = 0;             // graph node indices
  bool directed = false;                            // rivers
  bool reversed = false;                            // source is the link's to-node (it flows to -> from)
  double length = 0;                                // horizontal length of the link, in the CRS's units
  std::vector<std::uint32_t> upstream, downstream;  // edge indices (rivers)
};

struct NetworkGraph {
  std::vector<GraphNode> nodes;
  std::vector<GraphEdge> edges;
  std::size_t merged = 0;  // tile nodes that joined another (sum of copies - 1)
};

// Built from x in its current CRS (lengths in its units: build before reprojecting to
// a geographic CRS). The writers read positions and geometry from x, so x may be
// reprojected between building and writing.
NetworkGraph build_network_graph(const LevelExtract& x);

// GraphML (http://graphml.graphdrawing.org/xmlns), edgedefault directed, with key
// declarations. Node data: network, kind, x, y, z, tiles ("C_R:id ..." of the merged
// tile nodes). Edge data: network, tile, link_id, from_node, to_node, length, flow
// ("downstream" for rivers, "none" otherwise; those edges also carry directed="false"),
// upstream and downstream (space-separated edge ids). Ids: "n<i>", "e<i>".
void write_graphml(const NetworkGraph& g, const LevelExtract& x, const std::filesystem::path& out);

// GeoJSON FeatureCollection: a Point per graph node (id "n<i>"; network, kind, z, tiles)
// and a LineString per edge (id "e<i>", the link's geometry in source -> target order;
// network, source, target, tile, link_id, from_node, to_node, length, flow, upstream,
// downstream as arrays of edge ids). A "crs" member as write_geojson.
void write_graph_geojson(const NetworkGraph& g, const LevelExtract& x, const std::filesystem::path& out);

}  // namespace tnm
