#include "model/mesh.hpp"

#include <gtest/gtest.h>

#include "model/checks.hpp"
#include "support/synthetic.hpp"

namespace tnm {
namespace {

// A cols x rows grid of points triangulated with two CCW triangles per cell:
//
//   (0,1)---(1,1)
//     |  \    |
//     |    \  |
//   (0,0)---(1,0)
Mesh grid_mesh(int cols, int rows, PointStore& pts, std::uint32_t seed = 1) {
  test::Rng rng(seed);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) pts.add({double(c), double(r), rng.uniform(0, 10)}, kPointTerrain);
  Mesh m;
  auto id = [cols](int c, int r) { return static_cast<VertexId>(r * cols + c); };
  for (int r = 0; r + 1 < rows; ++r)
    for (int c = 0; c + 1 < cols; ++c) {
      m.add_triangle(id(c, r), id(c + 1, r), id(c, r + 1));
      m.add_triangle(id(c + 1, r), id(c + 1, r + 1), id(c, r + 1));
    }
  m.build_twins();
  return m;
}

}  // namespace

TEST(Mesh, ImplicitNextAndPrev) {
  EXPECT_EQ(Mesh::next(0), 1u);
  EXPECT_EQ(Mesh::next(2), 0u);
  EXPECT_EQ(Mesh::prev(3), 5u);
  EXPECT_EQ(Mesh::triangle(7), 2u);
}

TEST(Mesh, GridIsAValidDisk) {
  for (int n : {2, 3, 7, 20}) {
    PointStore pts;
    const Mesh m = grid_mesh(n, n + 1, pts, n);
    EXPECT_TRUE(check_mesh(m, pts).empty()) << n;
    std::size_t boundary = 0;
    for (HalfEdgeId h = 0; h < m.num_half_edges(); ++h) boundary += m.is_boundary(h);
    EXPECT_EQ(boundary, static_cast<std::size_t>(2 * (n - 1) + 2 * n));
  }
}

TEST(Mesh, FanRotationVisitsEveryIncidentTriangle) {
  PointStore pts;
  const Mesh m = grid_mesh(6, 5, pts);
  const auto out = m.outgoing_half_edges();
  std::vector<int> degree(pts.size(), 0);
  for (HalfEdgeId h = 0; h < m.num_half_edges(); ++h) ++degree[m.origin(h)];
  for (VertexId v = 0; v < pts.size(); ++v) {
    int seen = 0;
    HalfEdgeId h = out[v];
    const HalfEdgeId start = h;
    do {
      ASSERT_EQ(m.origin(h), v);
      ++seen;
      h = m.next_around(h);
    } while (h != kNone && h != start && seen < 100);
    EXPECT_EQ(seen, degree[v]) << "vertex " << v;
  }
}

TEST(Mesh, ChecksCatchBrokenMeshes) {
  PointStore pts;
  Mesh m = grid_mesh(4, 4, pts);
  Mesh broken_twin = m;
  broken_twin.set_twin(0, 5);
  EXPECT_FALSE(check_mesh(broken_twin, pts).empty());

  Mesh clockwise = m;
  const VertexId a = clockwise.origin(0), b = clockwise.origin(1);
  clockwise.set_origin(0, b);
  clockwise.set_origin(1, a);
  const auto cw = check_mesh(clockwise, pts);
  ASSERT_FALSE(cw.empty());
  bool named = false;
  for (const auto& p : cw) named |= p.find("clockwise") != std::string::npos;
  EXPECT_TRUE(named);

  // Two disconnected grids: V - E + F = 2, not a disk.
  PointStore pts2;
  Mesh two = grid_mesh(3, 3, pts2);
  const auto n = static_cast<VertexId>(pts2.size());
  for (VertexId v = 0; v < n; ++v) pts2.add({pts2[v].x + 10, pts2[v].y, 0}, kPointTerrain);
  const std::size_t nt = two.num_triangles();
  for (TriangleId t = 0; t < nt; ++t) two.add_triangle(two.vertex(t, 0) + n, two.vertex(t, 1) + n, two.vertex(t, 2) + n);
  two.build_twins();
  const auto problems = check_mesh(two, pts2);
  ASSERT_FALSE(problems.empty());
  EXPECT_NE(problems.back().find("Euler"), std::string::npos);
}

TEST(Mesh, NonManifoldEdgeIsRejected) {
  Mesh m;
  m.add_triangle(0, 1, 2);
  m.add_triangle(1, 0, 3);
  m.add_triangle(0, 1, 4);  // third use of edge 0-1
  EXPECT_THROW(m.build_twins(), std::exception);
  // Twice in one direction, with or without the opposite half-edge, either way round.
  for (const bool opposite : {false, true})
    for (const bool up : {false, true}) {
      Mesh d;
      const VertexId a = up ? 0 : 1, b = up ? 1 : 0;  // the repeated half-edge a -> b
      d.add_triangle(a, b, 2);
      d.add_triangle(a, b, 3);
      if (opposite) d.add_triangle(b, a, 4);
      EXPECT_THROW(d.build_twins(), std::exception) << opposite << up;
    }
}

TEST(Mesh, TwinsOfAGridArePairedBothWays) {
  PointStore pts;
  Mesh m = grid_mesh(5, 4, pts);
  m.build_twins();
  std::size_t boundary = 0;
  for (HalfEdgeId h = 0; h < m.num_half_edges(); ++h) {
    if (m.twin(h) == kNone) {
      ++boundary;
      continue;
    }
    EXPECT_EQ(m.twin(m.twin(h)), h);
    EXPECT_EQ(m.origin(m.twin(h)), m.dest(h));
    EXPECT_EQ(m.dest(m.twin(h)), m.origin(h));
  }
  EXPECT_EQ(boundary, 2u * (4 + 3));  // the outline of a 4 x 3-cell grid
}

TEST(Mesh, RemapVertices) {
  PointStore pts;
  Mesh m = grid_mesh(3, 3, pts);
  std::vector<VertexId> perm(pts.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = static_cast<VertexId>(perm.size() - 1 - i);
  pts.permute(perm);
  m.remap_vertices(perm);
  EXPECT_TRUE(check_mesh(m, pts).empty());
}

}  // namespace tnm
