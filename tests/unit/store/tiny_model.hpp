#pragma once
// A tiny hand-built two-level TNModel shared by the store and export tests.
//
// Finest level (level 1): a 5 x 4 grid of points, vertex v = 5*r + c at
// (x0 + 10c, y0 + 10r), two CCW triangles per cell split along "/":
//
//   r3  15--16--17--18--19        === river  (rivers: links 5-6-7-8 and 8-9)
//        | L/ | / | / # / |        #   road   (roads:  links 3-8 and 8-13-18)
//   r2  10--11--12--13--14        L   lake   (lakes:  ring 10-11-16-15-10)
//        | / | / | / # / |        B   bridge: road node over river node at vertex 8
//   r1   5===6===7===B===9
//        | / | / | / # / |
//   r0   0---1---2---3---4
//
// Coarse level (level 0) drops vertices 1, 2, 6 and 12 (the river chain becomes
// 5-7-8); its 18 triangles are listed in coarse_triangles(). The points are then
// renumbered so that level 0's 16 vertices come first (PointStore order), so the
// grid ids above are "grid ids", mapped by tiny_vertex().
#include <array>
#include <string>
#include <vector>

#include "model/checks.hpp"
#include "model/tn_model.hpp"

namespace tnm::test {

inline constexpr double kTinyX0 = 600000.25, kTinyY0 = 5200000.125;
inline constexpr std::uint32_t kTinyRemoved[4] = {1, 2, 6, 12};

// Grid id -> vertex id after the renumbering.
inline VertexId tiny_vertex(std::uint32_t grid_id) {
  VertexId kept = 0, removed = 16;
  for (std::uint32_t g = 0; g < 20; ++g) {
    const bool is_removed = g == 1 || g == 2 || g == 6 || g == 12;
    if (g == grid_id) return is_removed ? removed : kept;
    (is_removed ? removed : kept)++;
  }
  return kNone;
}

inline double tiny_z(int c, int r) { return 100 + 0.75 * c + 1.5 * r + 0.125 * ((5 * r + c) % 3); }

inline std::vector<std::array<VertexId, 3>> fine_triangles() {
  std::vector<std::array<VertexId, 3>> t;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      const VertexId a = 5 * r + c, b = a + 1, cc = a + 6, d = a + 5;
      t.push_back({a, b, cc});
      t.push_back({a, cc, d});
    }
  return t;
}

inline std::vector<std::array<VertexId, 3>> coarse_triangles() {
  return {{0, 3, 7},    {3, 8, 7},  {0, 7, 5},   {3, 4, 9},    {3, 9, 8},    {10, 11, 16},
          {10, 16, 15}, {8, 9, 14}, {8, 14, 13}, {13, 14, 19}, {13, 19, 18}, {5, 7, 11},
          {5, 11, 10},  {7, 8, 13}, {7, 13, 11}, {11, 13, 17}, {13, 18, 17}, {11, 17, 16}};
}

inline void mark_chain_edges(Mesh& mesh, const LinkChains& chains, NetworkClass cls) {
  for (std::size_t l = 0; l < chains.num_links(); ++l) {
    const auto c = chains.chain(static_cast<LinkId>(l));
    for (std::size_t i = 0; i + 1 < c.size(); ++i)
      for (HalfEdgeId h = 0; h < mesh.num_half_edges(); ++h)
        if ((mesh.origin(h) == c[i] && mesh.dest(h) == c[i + 1]) ||
            (mesh.origin(h) == c[i + 1] && mesh.dest(h) == c[i]))
          mesh.add_flags(h, kEdgeConstrained | edge_flag(cls));
  }
}

inline TNModel tiny_model() {
  TNModel m;
  m.crs_wkt =
      "PROJCS[\"WGS 84 / UTM zone 33N\",GEOGCS[\"WGS 84\",DATUM[\"WGS_1984\",SPHEROID[\"WGS 84\",6378137,"
      "298.257223563]],PRIMEM[\"Greenwich\",0],UNIT[\"degree\",0.0174532925199433]],PROJECTION["
      "\"Transverse_Mercator\"],PARAMETER[\"latitude_of_origin\",0],PARAMETER[\"central_meridian\",15],"
      "PARAMETER[\"scale_factor\",0.9996],PARAMETER[\"false_easting\",500000],PARAMETER[\"false_northing\",0]"
      ","
      "UNIT[\"metre\",1],AUTHORITY[\"EPSG\",\"32633\"]]";
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 5; ++c) {
      std::uint8_t f = kPointTerrain;
      if (c == 0 || c == 4 || r == 0 || r == 3) f |= kPointBorder;
      if ((c == 0 || c == 4) && (r == 0 || r == 3)) f |= kPointCorner | kPointLocked;
      m.points.add({kTinyX0 + 10 * c, kTinyY0 + 10 * r, tiny_z(c, r)}, f);
    }
  for (VertexId v : {5u, 6u, 7u, 8u, 9u, 3u, 13u, 18u}) m.points.add_flags(v, kPointNetwork);
  for (VertexId v : {10u, 11u, 16u, 15u}) m.points.add_flags(v, kPointNetwork | kPointLake);
  for (VertexId v : {5u, 8u, 9u, 10u, 3u, 18u}) m.points.add_flags(v, kPointNode);

  CurveNetwork rivers{"rivers", NetworkClass::river, {}, {}, {}};
  rivers.fields = {
      {"name", Field::Type::string}, {"width", Field::Type::real}, {"strahler", Field::Type::integer}};
  rivers.nodes = {{0, 5, NodeKind::end}, {1, 8, NodeKind::bridge}, {2, 9, NodeKind::end}};
  rivers.links = {{0, 0, 1, 17, 0, {"Elbe", "12.5", "3"}}, {1, 1, 2, 17, 1, {"Elbe", "", "3"}}};
  CurveNetwork lakes{"lakes", NetworkClass::lake, {{"hoh", Field::Type::real}}, {{0, 10, NodeKind::end}}, {}};
  lakes.links = {{0, 0, 0, 4, 0, {"101.5"}}};
  CurveNetwork roads{"roads", NetworkClass::road, {}, {}, {}};
  roads.fields = {{"ref", Field::Type::string}, {"lanes", Field::Type::integer}};
  roads.nodes = {{0, 3, NodeKind::end}, {1, 8, NodeKind::bridge, true, 108.5}, {2, 18, NodeKind::end}};
  roads.links = {{0, 0, 1, 9000000001LL, 0, {"B96", "2"}}, {1, 1, 2, 9000000001LL, 1, {"B96 \"Nord\"", "4"}}};
  m.networks = {rivers, lakes, roads};

  const auto chains = [](std::vector<std::vector<VertexId>> cs) {
    LinkChains lc;
    for (const auto& c : cs) lc.add_chain(c);
    return lc;
  };
  const auto make_level = [&](const std::vector<std::array<VertexId, 3>>& tris,
                              std::vector<VertexId> river0) {
    Level lv;
    for (const auto& t : tris) lv.mesh.add_triangle(t[0], t[1], t[2]);
    lv.mesh.build_twins();
    lv.chains = {chains({river0, {8, 9}}), chains({{10, 11, 16, 15, 10}}), chains({{3, 8}, {8, 13, 18}})};
    for (std::size_t n = 0; n < 3; ++n) mark_chain_edges(lv.mesh, lv.chains[n], m.networks[n].cls);
    return lv;
  };
  m.levels.push_back(make_level(coarse_triangles(), {5, 7, 8}));
  m.levels.push_back(make_level(fine_triangles(), {5, 6, 7, 8}));
  m.levels[0].tolerance = 0.5;
  m.levels[0].horizontal = 1.0;
  m.levels[0].max_error = 0.4375;
  m.levels[0].rmse = 0.1875;
  m.bridges = {{2, 1, 0, 1, 8, 108.5, tiny_z(3, 1)}};
  m.report.samples_read = 20;
  m.report.river_violations = 1;
  m.report.river_fixed = 2;
  m.report.river_max_change = 0.125;
  m.report.crossings = 1;
  m.report.warnings = {"river Elbe: 1 uphill step fixed", "lake 0: shore height from attribute hoh"};

  std::vector<VertexId> new_of_old(20);
  for (std::uint32_t g = 0; g < 20; ++g) new_of_old[g] = tiny_vertex(g);
  m.permute_vertices(new_of_old);
  m.points.set_level_sizes({16, 20});
  return m;
}

}  // namespace tnm::test
