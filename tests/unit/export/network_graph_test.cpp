// The network graph: border nodes of two tiles are one node, rivers run downstream with
// their upstream/downstream relations, and the GraphML and GeoJSON are well-formed and
// complete.
#include "export/network_graph.hpp"

#include <cpl_minixml.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "export_test_util.hpp"
#include "two_tiles.hpp"

namespace tnm {
namespace {

LevelExtract both(const std::array<TNModel, 2>& t, const Aoi* aoi = nullptr) {
  ExtractOptions o;
  o.surface = false;
  o.aoi = aoi;
  return extract_level(tiles_from_models({&t[0], &t[1]}, {"0_0", "1_0"}), o);
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// An attribute by name (CPLGetXMLValue reads "attr.name" as a path).
std::string attr(const CPLXMLNode* n, const std::string& name) {
  for (const CPLXMLNode* c = n->psChild; c; c = c->psNext)
    if (c->eType == CXT_Attribute && name == c->pszValue && c->psChild) return c->psChild->pszValue;
  return {};
}

// Edge index of a river link (tile, link id).
std::uint32_t edge_of(const NetworkGraph& g, const LevelExtract& x, std::uint32_t tile, LinkId id) {
  for (std::uint32_t e = 0; e < g.edges.size(); ++e) {
    const ExtractLink& l = x.networks[g.edges[e].network].links[g.edges[e].link];
    if (g.edges[e].network == 0 && l.tile == tile && l.id == id) return e;
  }
  return kNone;
}

TEST(NetworkGraph, BorderNodesMergeAndRiversRunDownstream) {
  const auto t = test::network_tiles();
  const LevelExtract x = both(t);
  const NetworkGraph g = build_network_graph(x);
  // Tile nodes: rivers 2 + 3, roads 0 + 3; the river's border node is in both tiles.
  EXPECT_EQ(g.nodes.size(), 2u + 3u + 3u - 1u);
  EXPECT_EQ(g.merged, 1u);
  EXPECT_EQ(g.edges.size(), 3u + 2u);  // every tile link
  std::size_t copies = 0;
  for (const auto& n : g.nodes) copies += n.copies;
  EXPECT_EQ(copies, 2u + 3u + 3u);
  // z along the river (two_post, row 1): 100.95 at c0, 100.41 at c2 (border), 100.24 at
  // c3 (bridge), 101.51 at c4: the last link flows from its end back to the bridge.
  const std::uint32_t e0 = edge_of(g, x, 0, 0), e1 = edge_of(g, x, 1, 0), e2 = edge_of(g, x, 1, 1);
  ASSERT_NE(e0, kNone);
  ASSERT_NE(e2, kNone);
  EXPECT_TRUE(g.edges[e0].directed);
  EXPECT_FALSE(g.edges[e0].reversed);
  EXPECT_FALSE(g.edges[e1].reversed);
  EXPECT_TRUE(g.edges[e2].reversed);
  EXPECT_EQ(g.edges[e0].target, g.edges[e1].source);  // through the merged border node
  EXPECT_EQ(g.edges[e2].target, g.edges[e1].target);  // both flow into the bridge node
  EXPECT_EQ(g.edges[e0].downstream, (std::vector<std::uint32_t>{e1}));
  EXPECT_EQ(g.edges[e1].upstream, (std::vector<std::uint32_t>{e0}));
  EXPECT_TRUE(g.edges[e1].downstream.empty());
  EXPECT_TRUE(g.edges[e2].upstream.empty());
  EXPECT_NEAR(g.edges[e0].length, 20.0, 1e-9);
  for (const auto& e : g.edges)
    if (e.network == 1) {
      EXPECT_FALSE(e.directed);
    }
}

class GraphFiles : public test::ExportDir {};

TEST_F(GraphFiles, GraphMlAndGeoJsonHoldEveryNodeAndEdge) {
  const auto t = test::network_tiles();
  const LevelExtract x = both(t);
  const NetworkGraph g = build_network_graph(x);
  write_graphml(g, x, dir_ / "g.graphml");
  const std::string text = slurp(dir_ / "g.graphml");
  CPLXMLNode* root = CPLParseXMLString(text.c_str());
  ASSERT_TRUE(root) << "not well-formed";
  const CPLXMLNode* gm = CPLGetXMLNode(root, "=graphml");
  ASSERT_TRUE(gm);
  EXPECT_STREQ(CPLGetXMLValue(gm, "xmlns", ""), "http://graphml.graphdrawing.org/xmlns");
  std::set<std::string> keys;
  std::size_t nodes = 0, edges = 0, undirected = 0;
  for (const CPLXMLNode* c = gm->psChild; c; c = c->psNext)
    if (c->eType == CXT_Element && std::string(c->pszValue) == "key")
      keys.insert(attr(c, "for") + ":" + attr(c, "attr.name"));
  for (const char* k : {"node:network", "node:kind", "node:x", "node:y", "node:z", "edge:link_id",
                        "edge:length", "edge:flow", "edge:upstream", "edge:downstream"})
    EXPECT_TRUE(keys.count(k)) << k;
  const CPLXMLNode* graph = CPLGetXMLNode(gm, "graph");
  ASSERT_TRUE(graph);
  EXPECT_STREQ(CPLGetXMLValue(graph, "edgedefault", ""), "directed");
  std::set<std::string> node_ids;
  for (const CPLXMLNode* c = graph->psChild; c; c = c->psNext) {
    if (c->eType != CXT_Element) continue;
    if (std::string(c->pszValue) == "node") {
      ++nodes;
      node_ids.insert(CPLGetXMLValue(c, "id", ""));
    }
    if (std::string(c->pszValue) == "edge") {
      ++edges;
      undirected += std::string(CPLGetXMLValue(c, "directed", "true")) == "false";
      EXPECT_TRUE(node_ids.count(CPLGetXMLValue(c, "source", ""))) << "edge before its nodes";
      EXPECT_TRUE(node_ids.count(CPLGetXMLValue(c, "target", "")));
    }
  }
  CPLDestroyXMLNode(root);
  EXPECT_EQ(nodes, g.nodes.size());
  EXPECT_EQ(edges, g.edges.size());
  EXPECT_EQ(undirected, 2u);  // the road's links

  write_graph_geojson(g, x, dir_ / "g.geojson");
  const nlohmann::json j = nlohmann::json::parse(slurp(dir_ / "g.geojson"));
  std::size_t points = 0, lines = 0;
  for (const auto& f : j["features"]) {
    if (f["properties"]["element"] == "node") ++points;
    if (f["properties"]["element"] == "edge") {
      ++lines;
      if (f["properties"]["network"] == "rivers") {
        EXPECT_TRUE(f["properties"]["upstream"].is_array());
      }
    }
  }
  EXPECT_EQ(points, g.nodes.size());
  EXPECT_EQ(lines, g.edges.size());
}

TEST(NetworkGraph, AnAoiGraphEndsInAoiNodes) {
  const auto t = test::network_tiles();
  const Aoi aoi = Aoi::box({test::kTwoX0 + 5, test::kTwoY0 - 5, test::kTwoX0 + 35, test::kTwoY0 + 15});
  const LevelExtract x = both(t, &aoi);
  const NetworkGraph g = build_network_graph(x);
  std::size_t aoi_nodes = 0;
  for (const auto& n : g.nodes) aoi_nodes += n.kind == NodeKind::aoi;
  EXPECT_EQ(aoi_nodes, 3u);  // two river cuts and one road cut
  EXPECT_EQ(g.edges.size(), 5u);
  EXPECT_EQ(g.merged, 1u);
}

}  // namespace
}  // namespace tnm
