// extract_level with networks: links cut exactly by the AOI end in `aoi` nodes at
// vertices of the clipped surface, nodes and bridges kept by position, the
// whole-triangles rules, and the schema checks across tiles.
#include "export/level_extract.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "core/error.hpp"
#include "export_test_util.hpp"
#include "two_tiles.hpp"

namespace tnm {
namespace {

using ::testing::HasSubstr;
const double X = test::kTwoX0, Y = test::kTwoY0;

LevelExtract extract(const std::array<TNModel, 2>& t, const Aoi* aoi, ClipMode mode = ClipMode::exact,
                     std::vector<std::string> nets = {}) {
  ExtractOptions o;
  o.aoi = aoi;
  o.mode = mode;
  o.networks = std::move(nets);
  return extract_level(tiles_from_models({&t[0], &t[1]}, {"0_0", "1_0"}), o);
}

const ExtractNetwork& net(const LevelExtract& x, const std::string& name) {
  for (const auto& n : x.networks)
    if (n.name == name) return n;
  throw std::runtime_error("no network " + name);
}

// Every link part runs along edges of the extract's surface, through its vertices.
void expect_links_on_surface(const LevelExtract& x) {
  std::map<std::pair<double, double>, std::uint32_t> at;
  for (std::uint32_t i = 0; i < x.surface.vertices.size(); ++i)
    at[{x.surface.vertices[i].x, x.surface.vertices[i].y}] = i;
  std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
  for (const auto& t : x.surface.triangles)
    for (int i = 0; i < 3; ++i) edges.insert(std::minmax(t[i], t[(i + 1) % 3]));
  for (const auto& n : x.networks)
    for (const auto& l : n.links) {
      for (std::size_t i = 0; i < l.points.size(); ++i) {
        const auto it = at.find({l.points[i].x, l.points[i].y});
        ASSERT_NE(it, at.end()) << n.name << " link " << l.id << " point " << i << " is not a surface vertex";
        // (An end may carry a deck's own z.)
        if (i > 0 && i + 1 < l.points.size()) {
          EXPECT_EQ(l.points[i].z, x.surface.vertices[it->second].z);
        }
        if (i > 0) {
          const auto prev = at.at({l.points[i - 1].x, l.points[i - 1].y});
          EXPECT_TRUE(edges.count(std::minmax(prev, it->second)))
              << n.name << " link " << l.id << " edge " << i;
        }
      }
    }
}

TEST(LevelExtract, WithoutAnAoiEverythingIsThereTileByTile) {
  const auto t = test::network_tiles();
  const LevelExtract x = extract(t, nullptr);
  EXPECT_TRUE(x.tiled);
  EXPECT_EQ(x.tiles, (std::vector<std::string>{"0_0", "1_0"}));
  EXPECT_EQ(net(x, "rivers").links.size(), 3u);
  EXPECT_EQ(net(x, "rivers").nodes.size(), 5u);
  EXPECT_EQ(net(x, "roads").links.size(), 2u);
  EXPECT_EQ(x.bridges.size(), 1u);
  EXPECT_EQ(x.surface.vertices.size(), 15u);
  EXPECT_EQ(x.welded, 3u);
  // The road's end at the bridge deck takes the deck's z.
  EXPECT_EQ(net(x, "roads").links[0].points.back().z, 112.5);
  expect_links_on_surface(x);
}

TEST(LevelExtract, ABoxCutsLinksExactlyWhereTheSurfaceIsCut) {
  const auto t = test::network_tiles();
  const Aoi aoi = Aoi::box({X + 5, Y - 5, X + 35, Y + 15});
  const LevelExtract x = extract(t, &aoi);
  const ExtractNetwork& rivers = net(x, "rivers");
  ASSERT_EQ(rivers.links.size(), 3u);
  // Tile 0: from a new aoi node at x = X + 5 to the border node; tile 1: border ->
  // bridge unchanged, bridge -> a new aoi node at x = X + 35.
  const ExtractLink &w = rivers.links[0], &e = rivers.links[2];
  EXPECT_EQ(w.tile, 0u);
  EXPECT_EQ(w.from, 2u);  // after the tile's own nodes 0 and 1
  EXPECT_EQ(w.to, 1u);
  EXPECT_EQ(w.points.front().x, X + 5);
  EXPECT_EQ(w.points.front().y, Y + 10);
  const Vec3 a = test::two_post(0, 1), b = test::two_post(1, 1);
  EXPECT_DOUBLE_EQ(w.points.front().z, a.z + 0.5 * (b.z - a.z));
  EXPECT_EQ(rivers.links[1].from, 0u);
  EXPECT_EQ(rivers.links[1].to, 1u);
  EXPECT_EQ(e.tile, 1u);
  EXPECT_EQ(e.from, 1u);
  EXPECT_EQ(e.to, 3u);
  EXPECT_EQ(e.points.back().x, X + 35);
  // Nodes: the ones inside plus the aoi nodes, each at its link's end.
  std::multiset<std::string> kinds;
  for (const auto& n : rivers.nodes) kinds.insert(to_string(n.kind));
  EXPECT_EQ(kinds, (std::multiset<std::string>{"border", "aoi", "border", "bridge", "aoi"}));
  for (const auto& n : rivers.nodes)
    if (n.kind == NodeKind::aoi) {
      const ExtractLink& l = n.tile == 0 ? w : e;
      EXPECT_EQ(n.position, n.tile == 0 ? l.points.front() : l.points.back());
    }
  // The road leaves the box at y = Y + 15 on its way to its north end.
  const ExtractNetwork& roads = net(x, "roads");
  ASSERT_EQ(roads.links.size(), 2u);
  EXPECT_EQ(roads.links[1].points.back().y, Y + 15);
  EXPECT_EQ(roads.links[1].to, 3u);
  EXPECT_EQ(roads.links[1].points.front().z, 112.5);  // still lifted at the deck
  EXPECT_EQ(x.bridges.size(), 1u);
  expect_links_on_surface(x);
}

TEST(LevelExtract, ANonConvexAoiCutsALinkIntoParts) {
  const auto t = test::network_tiles();
  // A U opening to the north: the river (y = Y + 10) crosses both arms, not the gap.
  const Aoi aoi = Aoi::polygon({{{X + 2, Y + 2},
                                 {X + 38, Y + 2},
                                 {X + 38, Y + 18},
                                 {X + 28, Y + 18},
                                 {X + 28, Y + 6},
                                 {X + 12, Y + 6},
                                 {X + 12, Y + 18},
                                 {X + 2, Y + 18}}});
  const LevelExtract x = extract(t, &aoi, ClipMode::exact, {"rivers"});
  const ExtractNetwork& rivers = net(x, "rivers");
  // Tile 0: X+2..X+12 (its border end lies in the gap); tile 1: link 0 from X+28 to the
  // bridge at X+30, link 1 from the bridge to X+38.
  ASSERT_EQ(rivers.links.size(), 3u);
  const auto& l = rivers.links;
  EXPECT_EQ(l[0].points.front().x, X + 2);
  EXPECT_EQ(l[0].points.back().x, X + 12);
  EXPECT_EQ(l[0].from, 2u);
  EXPECT_EQ(l[0].to, 3u);
  EXPECT_EQ(l[1].id, 0u);
  EXPECT_EQ(l[1].points.front().x, X + 28);
  EXPECT_EQ(l[1].from, 3u);
  EXPECT_EQ(l[1].to, 1u);
  EXPECT_EQ(l[2].id, 1u);
  EXPECT_EQ(l[2].from, 1u);
  EXPECT_EQ(l[2].to, 4u);
  EXPECT_EQ(l[2].points.back().x, X + 38);
  EXPECT_EQ(rivers.nodes.size(), 5u);  // the bridge and four aoi nodes
  EXPECT_EQ(x.bridges.size(), 1u);
  expect_links_on_surface(x);
}

TEST(LevelExtract, WholeTrianglesKeepLinkEdgesOfKeptTriangles) {
  const auto t = test::network_tiles();
  // Meets only cell (0, 0) of tile 0: the river keeps its first edge, cut at (X + 10, Y + 10).
  const Aoi aoi = Aoi::box({X + 2, Y + 2, X + 4, Y + 4});
  const LevelExtract x = extract(t, &aoi, ClipMode::whole_triangles);
  EXPECT_EQ(x.surface.triangles.size(), 2u);
  const ExtractNetwork& rivers = net(x, "rivers");
  ASSERT_EQ(rivers.links.size(), 1u);
  EXPECT_EQ(rivers.links[0].points, (std::vector<Vec3>{test::two_post(0, 1), test::two_post(1, 1)}));
  EXPECT_EQ(rivers.links[0].from, 0u);
  EXPECT_EQ(rivers.links[0].to, 2u);
  ASSERT_EQ(rivers.nodes.size(), 2u);  // the end node, and the aoi node at the kept vertex
  EXPECT_EQ(rivers.nodes[1].kind, NodeKind::aoi);
  EXPECT_EQ(rivers.nodes[1].position, test::two_post(1, 1));
  EXPECT_TRUE(net(x, "roads").links.empty());
  // Meets cell (2, 0) only: both of its triangles, with the border -> bridge river link
  // and the road's first link whole.
  const Aoi aoi2 = Aoi::box({X + 22, Y - 5, X + 28, Y + 5});
  const LevelExtract y = extract(t, &aoi2, ClipMode::whole_triangles);
  EXPECT_EQ(y.surface.triangles.size(), 2u);
  ASSERT_EQ(net(y, "rivers").links.size(), 1u);
  EXPECT_EQ(net(y, "rivers").links[0].from, 0u);
  EXPECT_EQ(net(y, "rivers").links[0].to, 1u);
  ASSERT_EQ(net(y, "roads").links.size(), 1u);
  EXPECT_EQ(y.bridges.size(), 1u);
  expect_links_on_surface(y);
}

TEST(LevelExtract, SchemaAndLevelChecksNameTheTile) {
  auto t = test::network_tiles();
  EXPECT_THAT(test::error_of<ConfigError>([&] { extract(t, nullptr, ClipMode::exact, {"canals"}); }),
              HasSubstr("unknown network 'canals'"));
  t[1].crs_wkt = "LOCAL_CS[\"other\"]";
  EXPECT_THAT(test::error_of<RuntimeError>([&] { extract(t, nullptr); }),
              HasSubstr("tile 1_0 has a different CRS than tile 0_0"));
  EXPECT_THAT(test::error_of<ConfigError>([&] { extract_level(ExportTiles{}, ExtractOptions{}); }),
              HasSubstr("no tiles"));
}

TEST(LevelExtract, OneModelHasNoTileColumnAndItsOwnSurface) {
  const auto t = test::network_tiles();
  ExtractOptions o;
  const LevelExtract x = extract_level(t[1], o);
  EXPECT_FALSE(x.tiled);
  EXPECT_EQ(x.surface.vertices, level_surface(t[1], 0).vertices);
  EXPECT_EQ(net(x, "roads").nodes.size(), 3u);
}

}  // namespace
}  // namespace tnm
