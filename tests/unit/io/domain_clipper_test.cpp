#include "io/domain_clipper.hpp"

#include <gtest/gtest.h>
#include <ogr_geometry.h>

#include <cmath>
#include <memory>

#include "support/synthetic.hpp"

namespace tnm::io_detail {
namespace {

double length(const std::vector<Vec3>& p) {
  double l = 0;
  for (std::size_t i = 1; i < p.size(); ++i) l += std::hypot(p[i].x - p[i - 1].x, p[i].y - p[i - 1].y);
  return l;
}

// A star-shaped (non-convex) outline, CCW.
std::vector<Vec2> star(int spikes) {
  std::vector<Vec2> out;
  for (int i = 0; i < 2 * spikes; ++i) {
    const double a = M_PI * i / spikes, r = i % 2 ? 250 : 480;
    out.push_back({500 + r * std::cos(a), 500 + r * std::sin(a)});
  }
  return out;
}

TEST(DomainClipper, ContainsAndOnOutline) {
  const DomainClipper c({{0, 0}, {10, 0}, {10, 10}, {0, 10}});
  EXPECT_TRUE(c.contains({5, 5}));
  EXPECT_TRUE(c.contains({0, 5}));
  EXPECT_TRUE(c.contains({10, 10}));
  EXPECT_FALSE(c.contains({10.001, 5}));
  EXPECT_FALSE(c.contains({-1, -1}));
  EXPECT_TRUE(c.on_outline({10, 3}));
  EXPECT_FALSE(c.on_outline({9, 3}));
}

TEST(DomainClipper, LineAlongTheOutlineIsKept) {
  const DomainClipper c({{0, 0}, {10, 0}, {10, 10}, {0, 10}});
  const std::vector<Vec3> line{{-5, 0, 0}, {15, 0, 20}};
  const auto pieces = c.clip(line);
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_EQ(pieces[0].points.front(), (Vec3{0, 0, 5}));
  EXPECT_EQ(pieces[0].points.back(), (Vec3{10, 0, 15}));
  EXPECT_TRUE(pieces[0].clipped_start);
  EXPECT_TRUE(pieces[0].clipped_end);
}

TEST(DomainClipper, TouchingTheOutlineFromInsideDoesNotSplit) {
  const DomainClipper c({{0, 0}, {10, 0}, {10, 10}, {0, 10}});
  const std::vector<Vec3> line{{2, 5, 0}, {10, 6, 0}, {2, 7, 0}};
  const auto pieces = c.clip(line);
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_TRUE(pieces[0].whole);
  EXPECT_EQ(pieces[0].points.size(), 3u);
}

// Property: on random walks and a non-convex outline, the pieces are inside, in
// digitized order, and their total length equals that of GEOS's intersection.
TEST(DomainClipper, MatchesGeosLengthOnRandomLines) {
  const auto outline = star(7);
  const DomainClipper c(outline);
  OGRPolygon poly;
  auto* ring = new OGRLinearRing;
  for (Vec2 p : outline) ring->addPoint(p.x, p.y);
  ring->addPoint(outline[0].x, outline[0].y);
  poly.addRingDirectly(ring);
  for (std::uint32_t seed = 1; seed <= 100; ++seed) {
    auto line = test::random_polyline(Box2{-100, -100, 1100, 1100}, 50 + seed % 200, seed);
    for (Vec3& p : line) p.z = p.x;  // z interpolates linearly: stays equal to x
    line.erase(
        std::unique(line.begin(), line.end(), [](const Vec3& a, const Vec3& b) { return a.xy() == b.xy(); }),
        line.end());
    const auto pieces = c.clip(line);
    double ours = 0;
    for (const auto& piece : pieces) {
      ours += length(piece.points);
      for (const Vec3& p : piece.points) {
        ASSERT_TRUE(c.contains(p.xy()));
        ASSERT_NEAR(p.z, p.x, 1e-9);
      }
    }
    OGRLineString ls;
    for (const Vec3& p : line) ls.addPoint(p.x, p.y);
    std::unique_ptr<OGRGeometry> g(ls.Intersection(&poly));
    ASSERT_TRUE(g);
    double geos = 0;
    if (wkbFlatten(g->getGeometryType()) == wkbLineString)
      geos = g->toLineString()->get_Length();
    else if (OGR_GT_IsSubClassOf(wkbFlatten(g->getGeometryType()), wkbGeometryCollection))
      for (const OGRGeometry* h : *g->toGeometryCollection())
        if (wkbFlatten(h->getGeometryType()) == wkbLineString) geos += h->toLineString()->get_Length();
    ASSERT_NEAR(ours, geos, 1e-7 * (1 + geos)) << "seed " << seed;
    // Pieces follow the line: the first piece starts at the line start when it is inside.
    if (c.contains(line.front().xy()) && !c.on_outline(line.front().xy())) {
      ASSERT_FALSE(pieces.empty());
      EXPECT_EQ(pieces.front().points.front(), line.front());
      EXPECT_FALSE(pieces.front().clipped_start);
    }
    for (std::size_t i = 1; i < pieces.size(); ++i) {
      EXPECT_TRUE(pieces[i - 1].clipped_end);
      EXPECT_TRUE(pieces[i].clipped_start);
    }
  }
}

}  // namespace
}  // namespace tnm::io_detail
