#include "model/checks.hpp"

#include <gtest/gtest.h>

#include "support/synthetic.hpp"

namespace tnm {

// One square, two triangles, a link along the diagonal:
//
//   3-----2
//   |   / |
//   | /   |
//   0-----1
TNModel square_model() {
  TNModel m;
  m.points.add({0, 0, 0}, kPointTerrain | kPointNode);
  m.points.add({1, 0, 0}, kPointTerrain);
  m.points.add({1, 1, 2}, kPointTerrain | kPointNode);
  m.points.add({0, 1, 0}, kPointTerrain);
  Level lv;
  lv.mesh.add_triangle(0, 1, 2);
  lv.mesh.add_triangle(0, 2, 3);
  lv.mesh.build_twins();
  for (HalfEdgeId h = 0; h < lv.mesh.num_half_edges(); ++h)
    if ((lv.mesh.origin(h) == 0 && lv.mesh.dest(h) == 2) || (lv.mesh.origin(h) == 2 && lv.mesh.dest(h) == 0))
      lv.mesh.set_flags(h, kEdgeConstrained | kEdgeRiver);
  CurveNetwork net;
  net.name = "rivers";
  net.cls = NetworkClass::river;
  net.nodes = {{0, 2, NodeKind::end}, {1, 0, NodeKind::end}};
  net.links = {{0, 0, 1, 7, 0, {}}};
  m.networks.push_back(net);
  LinkChains ch;
  const std::vector<VertexId> c{2, 0};
  ch.add_chain(c);
  lv.chains.push_back(ch);
  m.levels.push_back(lv);
  return m;
}

TEST(Checks, LinksArePathsOfConstrainedEdges) {
  TNModel m = square_model();
  EXPECT_TRUE(check_mesh(m.finest().mesh, m.points).empty());
  EXPECT_TRUE(check_links(m, 0).empty());
  EXPECT_TRUE(check_link_crossings(m, 0).empty());
  // Chain along an unconstrained edge:
  m.levels[0].chains[0] = LinkChains{};
  const std::vector<VertexId> c{2, 1, 0};
  m.levels[0].chains[0].add_chain(c);
  const auto problems = check_links(m, 0);
  ASSERT_FALSE(problems.empty());
  EXPECT_NE(problems[0].find("not constrained"), std::string::npos);
}

TEST(Checks, CrossingLinksAreFound) {
  TNModel m = square_model();
  // A second network along 1-3 would cross 0-2 (not a mesh edge, but the brute-force
  // segment test does not care).
  CurveNetwork roads;
  roads.name = "roads";
  roads.cls = NetworkClass::road;
  roads.nodes = {{0, 1, NodeKind::end}, {1, 3, NodeKind::end}};
  roads.links = {{0, 0, 1, 1, 0, {}}};
  m.networks.push_back(roads);
  LinkChains ch;
  const std::vector<VertexId> c{1, 3};
  ch.add_chain(c);
  m.levels[0].chains.push_back(ch);
  EXPECT_EQ(check_link_crossings(m, 0).size(), 1u);
}

TEST(Checks, VerticalErrorOfPlaneIsZeroAndOfSpikeIsItsHeight) {
  TNModel m = square_model();
  std::vector<Vec3> samples{{0.5, 0.25, 0.5}, {0.25, 0.5, 0.5}, {0.9, 0.1, 0.2}, {5, 5, 0}};
  // On triangle (0,1,2) the plane is z = 2y; on (0,2,3) z = 2x.
  const VerticalError e = measure_vertical_error(m.finest().mesh, m.points, samples);
  EXPECT_EQ(e.count, 3u);
  EXPECT_EQ(e.outside, 1u);
  EXPECT_NEAR(e.max, 0.0, 1e-12);
  samples[0].z = 3.5;
  const VerticalError e2 = measure_vertical_error(m.finest().mesh, m.points, samples);
  EXPECT_NEAR(e2.max, 3.0, 1e-12);
  EXPECT_EQ(e2.worst, 0u);
}

}  // namespace tnm
