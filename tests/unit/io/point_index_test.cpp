// The on-disk bucket index of a point layer without a fast spatial filter: a window
// gets exactly the points in the closed box, in reading order, whatever the bucket
// layout; nothing is left in the temporary directory.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <limits>

#include "core/error.hpp"
#include "gdal_fixtures.hpp"
#include "io/point_index.hpp"
#include "support/synthetic.hpp"

namespace tnm::io_detail {
namespace {

struct Added {
  double x, y, z;
  std::int64_t fid;
  std::uint64_t seq;
  bool bad;
};

// Points added in an order other than their seq (as scan_points adds the valid
// points and the bad ones in separate chunks).
std::shared_ptr<const PointIndex> build(const std::vector<Added>& pts) {
  PointIndex::Builder b;
  for (const Added& p : pts) {
    if (p.bad)
      b.add_bad(p.x, p.y, p.fid, p.seq, "bad " + std::to_string(p.fid % 3));
    else
      b.add(p.x, p.y, p.z, p.fid, p.seq);
  }
  return b.finish();
}

void expect_box(const PointIndex& index, const std::vector<Added>& pts, const Box2& box, const std::string& label) {
  SCOPED_TRACE(label);
  std::vector<const Added*> expected;
  for (const Added& p : pts)
    if (box.contains(p.x, p.y)) expected.push_back(&p);
  std::sort(expected.begin(), expected.end(), [](auto a, auto b) { return a->seq < b->seq; });
  const std::vector<IndexedPoint> got = index.in_box(box);
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    const Added& e = *expected[i];
    ASSERT_EQ(got[i].seq, e.seq) << i;
    ASSERT_EQ(got[i].x, e.x);
    ASSERT_EQ(got[i].y, e.y);
    ASSERT_EQ(got[i].fid, e.fid);
    ASSERT_EQ(got[i].bad != 0, e.bad);
    if (e.bad) {
      EXPECT_EQ(index.message(got[i].bad), "bad " + std::to_string(e.fid % 3));
    } else {
      ASSERT_EQ(got[i].z, e.z);
    }
  }
}

TEST(PointIndex, RandomBoxesGetThePointsInReadingOrder) {
  // More than one write chunk (2^18 points) and many buckets; clustered points, exact
  // duplicates of x, y, and points on bucket lines.
  test::Rng rng(91);
  std::vector<Added> pts;
  const std::size_t n = 300000;
  for (std::size_t i = 0; i < n; ++i) {
    double x = rng.uniform(0, 1000), y = rng.uniform(0, 400);
    if (i % 7 == 0) x = 100 + rng.uniform(0, 1), y = 50 + rng.uniform(0, 1);  // a dense cluster
    if (i % 1000 == 5) x = std::round(x / 10) * 10, y = std::round(y / 10) * 10;
    if (i % 5000 == 9 && !pts.empty()) x = pts.back().x, y = pts.back().y;
    pts.push_back({x, y, rng.uniform(-10, 10), static_cast<std::int64_t>(i / 2 + 1), i, i % 97 == 3});
  }
  // Reading order differs from the adding order: swap neighbours.
  for (std::size_t i = 0; i + 1 < n; i += 2) std::swap(pts[i], pts[i + 1]);
  const auto index = build(pts);
  ASSERT_EQ(index->size(), n);
  for (int k = 0; k < 40; ++k) {
    const double w = rng.uniform(0, 300), h = rng.uniform(0, 200);
    const double x = rng.uniform(-100, 1000), y = rng.uniform(-100, 400);
    Box2 b{x, y, x + w, y + h};
    if (k % 8 == 1) b.max_x = b.min_x;  // a line
    if (k % 8 == 2) b = {100.2, 50.2, 100.7, 50.9};  // inside the cluster
    expect_box(*index, pts, b, "box " + std::to_string(k));
  }
  const double inf = std::numeric_limits<double>::infinity();
  expect_box(*index, pts, {-inf, -inf, inf, inf}, "everything");
  expect_box(*index, pts, {-inf, 100, 5, inf}, "half-infinite");
  expect_box(*index, pts, {2000, 0, 3000, 400}, "outside");
  EXPECT_TRUE(index->in_box(Box2{}).empty());
  const Box2 nan_box{std::numeric_limits<double>::quiet_NaN(), 0, 10, 10};
  EXPECT_TRUE(index->in_box(nan_box).empty());
}

TEST(PointIndex, DegenerateExtents) {
  std::vector<Added> line, one;
  for (std::size_t i = 0; i < 20000; ++i)
    line.push_back({5.0, static_cast<double>(i % 3000), 1.0 * i, static_cast<std::int64_t>(i), i, false});
  one.push_back({3, 4, 5, 1, 0, false});
  for (const auto* pts : {&line, &one}) {
    const auto index = build(*pts);
    expect_box(*index, *pts, {5, 10, 5, 20}, "on the line");
    expect_box(*index, *pts, {0, 0, 10, 5000}, "around");
    expect_box(*index, *pts, {6, 0, 10, 5000}, "beside");
  }
  const auto none = PointIndex::Builder().finish();
  EXPECT_EQ(none->size(), 0u);
  EXPECT_TRUE(none->in_box({0, 0, 1, 1}).empty());
}

TEST(PointIndex, LeavesNothingInTheTemporaryDirectoryAndNamesItWhenItCannotWrite) {
  test::TempDir dir;
  const char* old = std::getenv("TMPDIR");
  const std::string saved = old ? old : "";
  ::setenv("TMPDIR", dir.path().c_str(), 1);
  {
    PointIndex::Builder b;
    for (int i = 0; i < 1000; ++i) b.add(i, i % 10, 0, i, i);
    const auto index = b.finish();
    EXPECT_EQ(index->in_box({0, 0, 999, 9}).size(), 1000u);
    EXPECT_TRUE(std::filesystem::is_empty(dir.path()));  // unlinked while in use
  }
  ::setenv("TMPDIR", (dir.path() / "missing").c_str(), 1);
  try {
    PointIndex::Builder b;
    ADD_FAILURE() << "expected RuntimeError";
  } catch (const RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("missing: cannot create a temporary file"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("TMPDIR"), std::string::npos) << e.what();
  }
  if (old)
    ::setenv("TMPDIR", saved.c_str(), 1);
  else
    ::unsetenv("TMPDIR");
}

}  // namespace
}  // namespace tnm::io_detail
