// AOI clipping of merged multi-tile levels: watertight, exact area, inside the AOI, on
// the level's surface (so the level's certified error holds), for random boxes and
// non-convex polygons, plus the canonical clip point itself.
#include "export/clip_level.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cstdlib>
#include <iomanip>
#include <optional>
#include <set>

#include "clip_test_util.hpp"
#include "core/error.hpp"
#include "export/check_watertight.hpp"
#include "export/level_extract.hpp"
#include "export/merge_level.hpp"
#include "grid_tiles.hpp"
#include "model/checks.hpp"
#include "support/synthetic.hpp"

namespace tnm {
namespace {

constexpr int kTiles = 3, kCells = 16;
constexpr double kTol = 1e-6;  // metres, for "on the outline" (coordinates ~ 5e6)

// TNM_EXPORT_STRESS=k runs k times as many random cases (a longer hunt for rare
// degeneracies than CI's).
int stress() {
  const char* e = std::getenv("TNM_EXPORT_STRESS");
  return e ? std::max(1, std::atoi(e)) : 1;
}

bool same_bits(const Vec3& a, const Vec3& b) {
  return std::bit_cast<std::uint64_t>(a.x) == std::bit_cast<std::uint64_t>(b.x) &&
         std::bit_cast<std::uint64_t>(a.y) == std::bit_cast<std::uint64_t>(b.y) &&
         std::bit_cast<std::uint64_t>(a.z) == std::bit_cast<std::uint64_t>(b.z);
}

TEST(EdgeLineCrossing, IsTheSameWhicheverWayTheEdgeAndLineRun) {
  test::Rng rng(7);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 a{rng.uniform(5e5, 5e5 + 100), rng.uniform(5e6, 5e6 + 100), rng.uniform(0, 100)};
    const Vec3 b{rng.uniform(5e5, 5e5 + 100), rng.uniform(5e6, 5e6 + 100), rng.uniform(0, 100)};
    Vec2 p{rng.uniform(5e5, 5e5 + 100), rng.uniform(5e6, 5e6 + 100)};
    Vec2 q{rng.uniform(5e5, 5e5 + 100), rng.uniform(5e6, 5e6 + 100)};
    if (i % 3 == 1) q.x = p.x;  // vertical
    if (i % 3 == 2) q.y = p.y;  // horizontal
    const auto side = [&](const Vec3& v) { return (q.x - p.x) * (v.y - p.y) - (q.y - p.y) * (v.x - p.x); };
    if (side(a) * side(b) >= 0) continue;
    const Vec3 x = edge_line_crossing(a, b, p, q);
    for (const Vec3& y :
         {edge_line_crossing(b, a, p, q), edge_line_crossing(a, b, q, p), edge_line_crossing(b, a, q, p)})
      ASSERT_TRUE(same_bits(x, y)) << i;
    if (i % 3 == 1) {
      EXPECT_EQ(x.x, p.x);
    }
    if (i % 3 == 2) {
      EXPECT_EQ(x.y, p.y);
    }
    // On the segment, and z linear along it.
    EXPECT_LE(std::sqrt(distance2_point_segment(x.xy(), a.xy(), b.xy())), 1e-8);
    const double t = std::hypot(x.x - a.x, x.y - a.y) / std::hypot(b.x - a.x, b.y - a.y);
    EXPECT_NEAR(x.z, a.z + t * (b.z - a.z), 1e-6);
  }
  // An endpoint on the line is returned as is; a line corner on the edge exactly.
  const Vec3 a{0, 0, 1}, b{10, 0, 3};
  EXPECT_EQ(edge_line_crossing(a, b, {0, -5}, {0, 5}), a);
  EXPECT_EQ(edge_line_crossing(a, b, {4, 0}, {7, 9}), (Vec3{4, 0, 1.8}));
}

std::vector<TNModel> make_tiles() {
  std::vector<TNModel> t;
  for (int i = 0; i < kTiles; ++i) t.push_back(test::grid_tile(i, kCells));
  return t;
}

std::vector<const TNModel*> pointers(const std::vector<TNModel>& t) {
  std::vector<const TNModel*> p;
  for (const auto& m : t) p.push_back(&m);
  return p;
}

LevelExtract clipped(const std::vector<TNModel>& tiles, std::size_t level, const Aoi& aoi,
                     ClipMode mode = ClipMode::exact) {
  ExtractOptions o;
  o.level = level;
  o.aoi = &aoi;
  o.mode = mode;
  return extract_level(tiles_from_models(pointers(tiles)), o);
}

// A coordinate for a random AOI: a post line, a random value, or a cell midline;
// sometimes beyond the domain.
double pick(test::Rng& rng, double lo, double hi) {
  const double u = rng.uniform(lo - 0.15 * (hi - lo), hi + 0.15 * (hi - lo));
  switch (rng.next() % 3) {
    case 0:
      return std::round(u / test::kGridStep) * test::kGridStep;
    case 1:
      return u;
    default:
      return (std::floor(u / test::kGridStep) + 0.5) * test::kGridStep;
  }
}

// All the checks of one clipped level against the unclipped one.
// Returns how many finest vertices were checked against the clipped surface.
std::size_t check_clip(const std::vector<TNModel>& tiles, std::size_t level, const Aoi& aoi,
                       double expected_area, const std::string& what) {
  SCOPED_TRACE(what + ", level " + std::to_string(level));
  const Box2 dom = test::grid_domain(kTiles, kCells);
  const LevelExtract x = clipped(tiles, level, aoi);
  const LevelSurface& s = x.surface;
  const LevelSurface full = merge_level(pointers(tiles), level);

  // Watertight: manifold, consistently oriented, boundary only on the AOI or domain outline.
  const WatertightReport w = check_watertight(s);
  EXPECT_EQ(w.non_manifold_edges, 0u);
  EXPECT_EQ(w.misoriented_edges, 0u);
  EXPECT_EQ(w.degenerate_triangles, 0u);
  const auto on_outline = [&](Vec2 p) {
    for (const auto& part : aoi.parts())
      if (test::ring_distance(p, part) <= kTol) return true;
    return std::abs(p.x - dom.min_x) <= kTol || std::abs(p.x - dom.max_x) <= kTol ||
           std::abs(p.y - dom.min_y) <= kTol || std::abs(p.y - dom.max_y) <= kTol;
  };
  std::size_t cracks = 0;
  for (const auto& [p, q] : w.boundary_segments)
    if (!on_outline(p) || !on_outline(q) || !on_outline({(p.x + q.x) / 2, (p.y + q.y) / 2})) ++cracks;
  EXPECT_EQ(cracks, 0u) << "boundary edges inside the AOI";
  // No two vertices at one place (the weld is exact).
  std::vector<Vec3> sorted = s.vertices;
  std::sort(sorted.begin(), sorted.end(),
            [](const Vec3& a, const Vec3& b) { return a.x != b.x ? a.x < b.x : a.y < b.y; });
  for (std::size_t i = 1; i < sorted.size(); ++i)
    EXPECT_FALSE(sorted[i].x == sorted[i - 1].x && sorted[i].y == sorted[i - 1].y) << "duplicate vertex";

  // Area of AOI ∩ domain, every triangle CCW.
  for (const auto& t : s.triangles)
    EXPECT_GT(test::tri_area(s.vertices[t[0]], s.vertices[t[1]], s.vertices[t[2]]), 0);
  EXPECT_NEAR(test::surface_area(s), expected_area, 1e-9 * std::max(1.0, expected_area));

  // Every vertex inside the AOI (or on its outline), and on the unclipped surface.
  const test::Locator on_full(full);
  for (const Vec3& v : s.vertices) {
    bool in = aoi.contains(v.xy());
    for (const auto& part : aoi.parts()) in = in || test::ring_distance(v.xy(), part) <= kTol;
    EXPECT_TRUE(in) << "vertex outside the AOI: " << v.x << " " << v.y;
    const auto z = on_full.z(v.xy(), 1e-7);
    EXPECT_TRUE(z.has_value()) << v.x << " " << v.y;
    if (z) {
      EXPECT_NEAR(v.z, *z, 1e-7);
    }
  }

  // The finest level's vertices inside the AOI: the clipped surface there is the
  // unclipped one, so their error stays within the level's (measured) maximum.
  const std::size_t finest = tiles[0].levels.size() - 1;
  double eps = 0;
  for (const TNModel& m : tiles)
    eps = std::max(eps, measure_vertical_error(m.levels[level].mesh, m.points, m.points.points()).max);
  if (s.triangles.empty()) return 0;
  const test::Locator on_clip(s);
  const LevelSurface fine = merge_level(pointers(tiles), finest);
  std::size_t checked = 0;
  for (const Vec3& v : fine.vertices) {
    if (!aoi.contains(v.xy())) continue;
    const auto zc = on_clip.z(v.xy(), 1e-9);
    // A post where the AOI only touches the domain (a point of contact) has no area
    // around it to keep.
    bool on_outline = false;
    for (const auto& part : aoi.parts()) on_outline = on_outline || test::ring_distance(v.xy(), part) <= kTol;
    if (!zc && on_outline) continue;
    EXPECT_TRUE(zc.has_value()) << "finest vertex in the AOI but not on the clipped surface: "
                                << std::setprecision(17) << v.x - test::kGridX0 << " " << v.y - test::kGridY0
                                << " ring distance " << test::ring_distance(v.xy(), aoi.parts()[0])
                                << " pieces " << aoi.pieces().size()
                                << " located with slack 1e-6: " << on_clip.z(v.xy(), 1e-6).has_value();
    if (!zc) continue;
    EXPECT_NEAR(*zc, *on_full.z(v.xy(), 1e-9), 1e-7);
    EXPECT_LE(std::abs(v.z - *zc), eps + 1e-7);
    ++checked;
  }
  return checked;
}

TEST(ClipLevel, RandomBoxesOnThreeTilesAreWatertightExactAndOnTheSurface) {
  const auto tiles = make_tiles();
  for (const TNModel& m : tiles)
    for (const Level& lv : m.levels) ASSERT_THAT(check_mesh(lv.mesh, m.points), ::testing::IsEmpty());
  const Box2 dom = test::grid_domain(kTiles, kCells);
  test::Rng rng(2024);
  int done = 0;
  std::size_t checked = 0;
  for (int iter = 0; done < 40 * stress() && iter < 400 * stress(); ++iter) {
    double x0 = pick(rng, dom.min_x - test::kGridX0, dom.max_x - test::kGridX0) + test::kGridX0;
    double x1 = pick(rng, dom.min_x - test::kGridX0, dom.max_x - test::kGridX0) + test::kGridX0;
    double y0 = pick(rng, dom.min_y - test::kGridY0, dom.max_y - test::kGridY0) + test::kGridY0;
    double y1 = pick(rng, dom.min_y - test::kGridY0, dom.max_y - test::kGridY0) + test::kGridY0;
    if (x0 > x1) std::swap(x0, x1);
    if (y0 > y1) std::swap(y0, y1);
    const Box2 b{x0, y0, x1, y1};
    if (!(x1 - x0 > 1 && y1 - y0 > 1) || !b.intersects(dom)) continue;
    const Box2 in{std::max(x0, dom.min_x), std::max(y0, dom.min_y), std::min(x1, dom.max_x),
                  std::min(y1, dom.max_y)};
    if (in.empty() || in.width() <= 0 || in.height() <= 0) continue;
    const Aoi aoi = Aoi::box(b);
    for (std::size_t level : {0u, 1u})
      checked += check_clip(tiles, level, aoi, in.width() * in.height(), "box " + std::to_string(iter));
    ++done;
  }
  EXPECT_EQ(done, 40 * stress());
  EXPECT_GT(checked, 1000u);
}

// A random star-shaped (so simple, and non-convex) polygon, some corners on posts.
std::vector<Vec2> star(test::Rng& rng, const Box2& dom) {
  const Vec2 c{rng.uniform(dom.min_x, dom.max_x), rng.uniform(dom.min_y, dom.max_y)};
  const int k = 5 + static_cast<int>(rng.next() % 10);
  std::vector<double> ang;
  for (int i = 0; i < k; ++i) ang.push_back(rng.uniform(0, 2 * M_PI));
  std::sort(ang.begin(), ang.end());
  std::vector<Vec2> r;
  for (double a : ang) {
    const double rad = rng.uniform(15, 140);
    Vec2 p{c.x + rad * std::cos(a), c.y + rad * std::sin(a)};
    if (rng.next() % 3 == 0) {  // onto a post
      p.x = test::kGridX0 + std::round((p.x - test::kGridX0) / test::kGridStep) * test::kGridStep;
      p.y = test::kGridY0 + std::round((p.y - test::kGridY0) / test::kGridStep) * test::kGridStep;
    }
    r.push_back(p);
  }
  return r;
}

TEST(ClipLevel, RandomNonConvexPolygonsAreWatertightExactAndOnTheSurface) {
  const auto tiles = make_tiles();
  const Box2 dom = test::grid_domain(kTiles, kCells);
  test::Rng rng(99);
  int done = 0, nonconvex = 0;
  std::size_t checked = 0;
  for (int iter = 0; done < 30 * stress() && iter < 300 * stress(); ++iter) {
    const auto ring = star(rng, dom);
    std::optional<Aoi> aoi;
    try {
      aoi = Aoi::polygon({ring});
    } catch (const InputError&) {
      continue;  // snapping made it degenerate or self-touching
    }
    const double expect = std::abs(test::ring_area(test::clip_ring_to_box(aoi->parts()[0], dom)));
    if (expect < 1) continue;
    nonconvex += aoi->pieces().size() > 1;
    EXPECT_NEAR(aoi->area(), std::abs(test::ring_area(aoi->parts()[0])), 1e-9 * aoi->area());
    for (std::size_t level : {0u, 1u})
      checked += check_clip(tiles, level, *aoi, expect, "polygon " + std::to_string(iter));
    ++done;
  }
  EXPECT_EQ(done, 30 * stress());
  EXPECT_GT(checked, 1000u);
  EXPECT_GT(nonconvex, 15);
}

TEST(ClipLevel, TwoDisjointPartsAndAHandMadeLShape) {
  const auto tiles = make_tiles();
  const double X = test::kGridX0, Y = test::kGridY0;
  // An L whose corners are posts and whose edges run along grid lines and tile borders.
  const std::vector<Vec2> L = {{X + 100, Y + 20}, {X + 330, Y + 20},  {X + 330, Y + 70},
                               {X + 160, Y + 70}, {X + 160, Y + 150}, {X + 100, Y + 150}};
  const std::vector<Vec2> tri = {{X + 400, Y + 10}, {X + 470, Y + 15.5}, {X + 420, Y + 140.25}};
  const Aoi aoi = Aoi::polygon({L, tri});
  EXPECT_EQ(aoi.parts().size(), 2u);
  EXPECT_GE(aoi.pieces().size(), 3u);
  const double expect = std::abs(test::ring_area(L)) + std::abs(test::ring_area(tri));
  for (std::size_t level : {0u, 1u}) check_clip(tiles, level, aoi, expect, "L + triangle");
  // The L alone on the finest grid: every vertex is a post, nothing is created.
  const LevelExtract x = clipped(tiles, 1, Aoi::polygon({L}));
  for (const Vec3& v : x.surface.vertices) {
    EXPECT_EQ(std::fmod(v.x - X, 10.0), 0.0);
    EXPECT_EQ(std::fmod(v.y - Y, 10.0), 0.0);
  }
}

TEST(ClipLevel, TheBoxOfOneTileGivesThatTileExactly) {
  const auto tiles = make_tiles();
  const double X = test::kGridX0, Y = test::kGridY0;
  const Aoi aoi = Aoi::box({X + 160, Y, X + 320, Y + 160});  // tile 1 exactly
  for (std::size_t level : {0u, 1u}) {
    const LevelExtract x = clipped(tiles, level, aoi);
    const LevelSurface own = level_surface(tiles[1], level);
    EXPECT_EQ(x.surface.vertices, own.vertices);
    EXPECT_EQ(x.surface.triangles, own.triangles);
  }
}

TEST(ClipLevel, WithoutAnAoiTheExtractIsTheMerge) {
  const auto tiles = make_tiles();
  for (std::size_t level : {0u, 1u}) {
    ExtractOptions o;
    o.level = level;
    const LevelExtract x = extract_level(tiles_from_models(pointers(tiles)), o);
    const LevelSurface m = merge_level(pointers(tiles), level);
    EXPECT_EQ(x.surface.vertices, m.vertices);
    EXPECT_EQ(x.surface.triangles, m.triangles);
    // Tiles share exactly their border posts: (n/s + 1) per shared border line.
    std::size_t sum = 0;
    for (const auto& t : tiles) sum += level_surface(t, level).vertices.size();
    const std::size_t per_border = level == 1 ? kCells + 1 : kCells / 2 + 1;
    EXPECT_EQ(x.surface.vertices.size(), sum - (kTiles - 1) * per_border);
    EXPECT_EQ(x.welded, (kTiles - 1) * per_border);
  }
}

TEST(ClipLevel, WholeTrianglesKeepsEveryTriangleThatMeetsTheAoi) {
  const auto tiles = make_tiles();
  const Box2 dom = test::grid_domain(kTiles, kCells);
  test::Rng rng(5);
  for (int iter = 0; iter < 20 * stress(); ++iter) {
    const auto ring = star(rng, dom);
    std::optional<Aoi> aoi;
    try {
      aoi = Aoi::polygon({ring});
    } catch (const InputError&) {
      continue;
    }
    for (std::size_t level : {0u, 1u}) {
      const LevelExtract whole = clipped(tiles, level, *aoi, ClipMode::whole_triangles);
      const LevelExtract exact = clipped(tiles, level, *aoi);
      const LevelSurface full = merge_level(pointers(tiles), level);
      const WatertightReport w = check_watertight(whole.surface);
      EXPECT_EQ(w.non_manifold_edges + w.misoriented_edges + w.degenerate_triangles, 0u);
      // Whole triangles are a subset of the level's (by coordinates) ...
      std::set<std::array<double, 6>> all;
      for (const auto& t : full.triangles) {
        const Vec3 &a = full.vertices[t[0]], &b = full.vertices[t[1]], &c = full.vertices[t[2]];
        all.insert({a.x, a.y, b.x, b.y, c.x, c.y});
      }
      for (const auto& t : whole.surface.triangles) {
        const Vec3 &a = whole.surface.vertices[t[0]], &b = whole.surface.vertices[t[1]],
                   &c = whole.surface.vertices[t[2]];
        EXPECT_TRUE(all.count({a.x, a.y, b.x, b.y, c.x, c.y}));
      }
      // ... that covers the exact clip: every clipped piece lies in a kept triangle.
      const test::Locator on_whole(whole.surface);
      for (const auto& t : exact.surface.triangles) {
        const Vec3 &a = exact.surface.vertices[t[0]], &b = exact.surface.vertices[t[1]],
                   &c = exact.surface.vertices[t[2]];
        EXPECT_TRUE(on_whole.z({(a.x + b.x + c.x) / 3, (a.y + b.y + c.y) / 3}).has_value());
      }
      EXPECT_GE(test::surface_area(whole.surface), test::surface_area(exact.surface) * (1 - 1e-12));
    }
  }
}

}  // namespace
}  // namespace tnm
