#pragma once
// Two hand-built adjacent tiles of a 10 m grid, 0_0 (west) and 1_0 (east), sharing the
// border V_1_0 on x = X0 + 20. Both tiles compute a post's x, y, z from its global grid
// column and row with the same expressions, so the three border posts are
// bit-identical in both tiles (as the tiling guarantees for real tiles).
//
//        tile 0_0                  tile 1_0
//   r2  a6---a7---a8  ||  b6---b7---b8       a8 == b6, a5 == b3, a2 == b0
//        | /  | /  |  ||   | /  | /  |       (the same posts, one copy per tile)
//   r1  a3---a4---a5  ||  b3---b4---b5
//        | /  | /  |  ||   | /  | /  |       cells split along "/", CCW triangles
//   r0  a0---a1---a2  ||  b0---b1---b2
//       c0   c1   c2      c2   c3   c4       (global columns; x = X0 + 10 c)
//
// Level 1 (finest) uses all 9 posts of a tile (8 triangles); level 0 only the corners
// (a0 a2 a8, a0 a8 a6: 2 triangles), so the border midpoint a5 == b3 is dropped by both.
// Points are stored level 0 first; tile 1_0 stores its level-1 posts in another order
// (so its vertex ids differ from tile 0_0's pattern).
//
// With networks (single-level tiles, network_tiles()): a river runs a3-a4-a5 | b3-b4-b5,
// cut at the border node a5 / b3 (kind border in both tiles); in tile 1_0 a road
// b1-b4-b7 crosses it on a bridge at b4 (deck 112.5).
#include <array>
#include <cmath>
#include <vector>

#include "model/tn_model.hpp"

namespace tnm::test {

inline constexpr double kTwoX0 = 600000.25, kTwoY0 = 5200000.125;

inline Vec3 two_post(int gc, int gr) {
  return {kTwoX0 + 10.0 * gc, kTwoY0 + 10.0 * gr,
          100.0 + 0.37 * gc + 0.11 * gr * gr + std::sin(gc * 1.3 + gr)};
}

// Local post g = 3 r + c of a tile -> its index in the tile's PointStore.
inline std::array<VertexId, 9> two_tile_ids(int tile_col) {
  const std::array<int, 5> west = {1, 3, 4, 5, 7}, east = {4, 7, 1, 5, 3};
  const auto& rest = tile_col == 0 ? west : east;
  std::array<VertexId, 9> id{};
  VertexId next = 0;
  for (int g : {0, 2, 6, 8}) id[g] = next++;
  for (int g : rest) id[g] = next++;
  return id;
}

inline TNModel two_tile(int tile_col, bool two_levels = true) {
  TNModel m;
  m.crs_wkt = "LOCAL_CS[\"two tiles\"]";
  const auto id = two_tile_ids(tile_col);
  std::array<Vec3, 9> pos{};
  std::array<std::uint8_t, 9> flags{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const int g = 3 * r + c;
      pos[id[g]] = two_post(2 * tile_col + c, r);
      std::uint8_t f = kPointTerrain;
      if (c == 0 || c == 2 || r == 0 || r == 2) f |= kPointBorder;
      if ((c == 0 || c == 2) && (r == 0 || r == 2)) f |= kPointCorner | kPointLocked;
      flags[id[g]] = f;
    }
  for (int i = 0; i < 9; ++i) m.points.add(pos[i], flags[i]);
  const auto V = [&](int c, int r) { return id[3 * r + c]; };
  Level fine;
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) {
      fine.mesh.add_triangle(V(c, r), V(c + 1, r), V(c + 1, r + 1));
      fine.mesh.add_triangle(V(c, r), V(c + 1, r + 1), V(c, r + 1));
    }
  fine.mesh.build_twins();
  if (two_levels) {
    Level coarse;
    coarse.mesh.add_triangle(V(0, 0), V(2, 0), V(2, 2));
    coarse.mesh.add_triangle(V(0, 0), V(2, 2), V(0, 2));
    coarse.mesh.build_twins();
    coarse.tolerance = 2;
    m.levels = {coarse, fine};
    m.points.set_level_sizes({4, 9});
  } else {
    m.levels = {fine};
    m.points.set_level_sizes({9});
  }
  return m;
}

// The tile's vertex at global post (gc, gr).
inline VertexId two_vertex(int tile_col, int gc, int gr) {
  return two_tile_ids(tile_col)[3 * gr + (gc - 2 * tile_col)];
}

inline void two_mark(Level& lv, const LinkChains& chains, NetworkClass cls) {
  for (std::size_t l = 0; l < chains.num_links(); ++l) {
    const auto c = chains.chain(static_cast<LinkId>(l));
    for (std::size_t i = 0; i + 1 < c.size(); ++i)
      for (HalfEdgeId h = 0; h < lv.mesh.num_half_edges(); ++h)
        if ((lv.mesh.origin(h) == c[i] && lv.mesh.dest(h) == c[i + 1]) ||
            (lv.mesh.origin(h) == c[i + 1] && lv.mesh.dest(h) == c[i]))
          lv.mesh.add_flags(h, kEdgeConstrained | edge_flag(cls));
  }
}

// Single-level tiles with the river and road of the drawing.
inline std::array<TNModel, 2> network_tiles() {
  std::array<TNModel, 2> t = {two_tile(0, false), two_tile(1, false)};
  const auto chain = [](std::vector<std::vector<VertexId>> cs) {
    LinkChains lc;
    for (const auto& c : cs) lc.add_chain(c);
    return lc;
  };
  const std::vector<Field> river_fields = {{"name", Field::Type::string}, {"width", Field::Type::real}};
  const std::vector<Field> road_fields = {{"ref", Field::Type::string}};
  {
    TNModel& a = t[0];
    const auto v = [](int gc, int gr) { return two_vertex(0, gc, gr); };
    CurveNetwork rivers{"rivers", NetworkClass::river, river_fields, {}, {}};
    rivers.nodes = {{0, v(0, 1), NodeKind::end}, {1, v(2, 1), NodeKind::border}};
    rivers.links = {{0, 0, 1, 7, 0, {"Spree", "20"}}};
    CurveNetwork roads{"roads", NetworkClass::road, road_fields, {}, {}};
    a.networks = {rivers, roads};
    a.levels[0].chains = {chain({{v(0, 1), v(1, 1), v(2, 1)}}), chain({})};
    two_mark(a.levels[0], a.levels[0].chains[0], NetworkClass::river);
  }
  {
    TNModel& b = t[1];
    const auto v = [](int gc, int gr) { return two_vertex(1, gc, gr); };
    CurveNetwork rivers{"rivers", NetworkClass::river, river_fields, {}, {}};
    rivers.nodes = {
        {0, v(2, 1), NodeKind::border}, {1, v(3, 1), NodeKind::bridge}, {2, v(4, 1), NodeKind::end}};
    rivers.links = {{0, 0, 1, 7, 1, {"Spree", "20"}}, {1, 1, 2, 7, 2, {"Spree", "x"}}};
    CurveNetwork roads{"roads", NetworkClass::road, road_fields, {}, {}};
    roads.nodes = {{0, v(3, 0), NodeKind::end},
                   {1, v(3, 1), NodeKind::bridge, true, 112.5},
                   {2, v(3, 2), NodeKind::end}};
    roads.links = {{0, 0, 1, 9, 0, {"B1"}}, {1, 1, 2, 9, 1, {"B1"}}};
    b.networks = {rivers, roads};
    b.levels[0].chains = {chain({{v(2, 1), v(3, 1)}, {v(3, 1), v(4, 1)}}),
                          chain({{v(3, 0), v(3, 1)}, {v(3, 1), v(3, 2)}})};
    two_mark(b.levels[0], b.levels[0].chains[0], NetworkClass::river);
    two_mark(b.levels[0], b.levels[0].chains[1], NetworkClass::road);
    b.bridges = {{1, 1, 0, 1, v(3, 1), 112.5, b.points[v(3, 1)].z}};
  }
  for (TNModel& m : t)
    for (VertexId v = 0; v < m.points.size(); ++v)
      for (const auto& net : m.networks)
        for (const auto& n : net.nodes)
          if (n.vertex == v) m.points.add_flags(v, kPointNode | kPointNetwork);
  return t;
}

}  // namespace tnm::test
