// `tnm qa` on a store built by the real tiled pipeline from a small synthetic job: the
// clean store passes; a store built with the bridge rule off (a road crossing a river at
// water level) and then tampered with (an uphill river step, a lake spike, a
// self-intersecting river, a road vertex moved across the river, a border vertex offset
// in one tile) fails, with each fault named at its tile, level, network, link and place.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "partition/tile_key.hpp"
#include "qa/inspect_store.hpp"
#include "qa/run_qa.hpp"
#include "qa_fixtures.hpp"
#include "store/manifest.hpp"
#include "store/tile_file.hpp"

namespace tnm {
namespace {
namespace fs = std::filesystem;
using test::QaTempDir;

double dist(double x0, double y0, double x1, double y1) { return std::hypot(x1 - x0, y1 - y0); }

std::vector<QaFinding> of_check(const QaReport& r, const std::string& check) {
  std::vector<QaFinding> out;
  for (const QaFinding& f : r.findings.kept())
    if (f.check == check) out.push_back(f);
  return out;
}

std::uint32_t network_index(const TNModel& m, const std::string& name) {
  for (std::uint32_t n = 0; n < m.networks.size(); ++n)
    if (m.networks[n].name == name) return n;
  ADD_FAILURE() << "no network " << name;
  return 0;
}

bool plain(const TNModel& m, VertexId v) {
  return (m.points.flags(v) & (kPointNode | kPointBorder | kPointCorner | kPointLocked)) == 0;
}

// The first plain lake-interior vertex (lake flag, not on a shore), or kNone.
VertexId lake_interior_vertex(const TNModel& m) {
  const std::uint32_t ln = network_index(m, "lakes");
  std::vector<std::uint8_t> shore(m.points.size(), 0);
  for (const VertexId v : m.finest().chains[ln].vertices) shore[v] = 1;
  for (VertexId v = 0; v < m.points.size(); ++v)
    if ((m.points.flags(v) & kPointLake) && !shore[v] && plain(m, v)) return v;
  return kNone;
}

class QaPlantedFaults : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new QaTempDir("faults");
    fs::create_directories(dir_->path() / "clean");
    fs::create_directories(dir_->path() / "faulty");
    clean_ = new test::SyntheticJob(test::build_synthetic_job(dir_->path() / "clean", true));
    faulty_ = new test::SyntheticJob(test::build_synthetic_job(dir_->path() / "faulty", false));
  }
  static void TearDownTestSuite() {
    delete clean_;
    delete faulty_;
    delete dir_;
  }
  static QaTempDir* dir_;
  static test::SyntheticJob *clean_, *faulty_;
};
QaTempDir* QaPlantedFaults::dir_ = nullptr;
test::SyntheticJob* QaPlantedFaults::clean_ = nullptr;
test::SyntheticJob* QaPlantedFaults::faulty_ = nullptr;

TEST_F(QaPlantedFaults, CleanStorePasses) {
  const QaReport r = inspect_store(clean_->store);
  for (const QaFinding& f : r.findings.kept()) ADD_FAILURE() << f.check << ": " << f.message;
  EXPECT_EQ(r.status, "PASS");
  EXPECT_EQ(status_line(r), "PASS");
  EXPECT_EQ(r.tiles, 2u);
  ASSERT_EQ(r.levels.size(), 4u);
  // The checks looked at something: a bridge, a lake interior, rivers, a shared border.
  EXPECT_EQ(r.hydrology.bridges_total, 1u);
  ASSERT_EQ(r.hydrology.bridges.size(), 1u);
  EXPECT_LT(dist(r.hydrology.bridges[0].x, r.hydrology.bridges[0].y, clean_->crossing.x, clean_->crossing.y),
            1.0);
  EXPECT_GE(r.hydrology.bridges[0].deck_z, r.hydrology.bridges[0].water_z);
  EXPECT_GE(r.hydrology.lake_regions, 1u);
  EXPECT_GE(r.hydrology.river_links, 2u);
  std::size_t compared = 0;
  for (const QaBorder& b : r.borders)
    if (b.compared) {
      ++compared;
      ASSERT_EQ(b.levels.size(), 4u);
      for (const QaBorderLevel& l : b.levels) {
        EXPECT_EQ(l.mismatches, 0u);
        EXPECT_GT(l.vertices_a, 2u);
        EXPECT_EQ(l.vertices_a, l.vertices_b);
      }
    }
  EXPECT_EQ(compared, 1u);  // V_1_0 between tiles 0_0 and 1_0
  // Measured errors agree with the manifest and stay within the tolerances.
  const Manifest m = read_manifest(clean_->store);
  for (std::size_t k = 0; k < r.levels.size(); ++k) {
    EXPECT_NEAR(r.levels[k].max_error, m.levels[k].max_error, 1e-9);
    EXPECT_NEAR(r.levels[k].rmse, m.levels[k].rmse, 1e-9);
    EXPECT_LE(r.levels[k].max_error, r.levels[k].tolerance + 1e-9);
  }
  EXPECT_DOUBLE_EQ(r.levels[0].tolerance, 5);
  EXPECT_DOUBLE_EQ(r.levels[3].tolerance, 0);
  std::uint64_t hist = 0;
  for (auto c : r.levels[0].histogram.counts) hist += c;
  EXPECT_EQ(hist + r.levels[0].vertices, r.levels[0].samples);
}

TEST_F(QaPlantedFaults, EachPlantedFaultIsNamedAtItsPlace) {
  const fs::path store = faulty_->store;
  // Before tampering: the road crosses the river at water level (no bridge rule).
  {
    const QaReport r = inspect_store(store);
    EXPECT_EQ(r.status, "FAIL");
    ASSERT_TRUE(r.first_failure);
    EXPECT_EQ(r.first_failure->check, "crossing_without_bridge");
    EXPECT_EQ(r.findings.count("crossing_without_bridge"), 1u);
    EXPECT_EQ(r.hydrology.bridges_total, 0u);
  }

  struct Planted {
    Vec3 uphill_vertex{}, spike{}, border_vertex{}, moved_from{}, moved_to{};
    double uphill_reach = 0;
    std::size_t border_levels = 0;
    LinkId uphill_link = 0, self_link = 0;
    Box2 self_box;
  } p;
  const Manifest man = read_manifest(store);
  ASSERT_TRUE(man.tiling);
  const double border_x = man.tiling->x0 + man.tiling->size_x;

  test::rewrite_tile(store, "0_0", [&](TNModel& m) {
    // 1. An uphill river step: lower an interior river vertex by 30 m.
    const std::uint32_t rn = network_index(m, "rivers");
    const LinkChains& rc = m.finest().chains[rn];
    bool done = false;
    for (LinkId l = 0; l < rc.num_links() && !done; ++l) {
      const auto c = rc.chain(l);
      for (std::size_t i = 2; i + 2 < c.size() && !done; ++i)
        if (plain(m, c[i])) {
          m.points[c[i]].z -= 30;
          p.uphill_vertex = m.points[c[i]];
          p.uphill_link = l;
          p.uphill_reach =
              std::max(dist(m.points[c[i]].x, m.points[c[i]].y, m.points[c[i - 1]].x, m.points[c[i - 1]].y),
                       dist(m.points[c[i]].x, m.points[c[i]].y, m.points[c[i + 1]].x, m.points[c[i + 1]].y));
          done = true;
        }
    }
    ASSERT_TRUE(done) << "no interior river vertex in tile 0_0";

    // 2. A link crossing without a node: a road vertex moved across the river.
    const std::uint32_t dn = network_index(m, "roads");
    const LinkChains& dc = m.finest().chains[dn];
    double best = 1e300;
    VertexId moved = kNone;
    Vec2 target{};
    for (const VertexId v : dc.vertices) {
      if (!plain(m, v)) continue;
      const Vec3 q = m.points[v];
      for (std::size_t j = 0; j + 1 < faulty_->river.size(); ++j) {
        const Vec2 a = faulty_->river[j], b = faulty_->river[j + 1];
        const double t = std::clamp(((q.x - a.x) * (b.x - a.x) + (q.y - a.y) * (b.y - a.y)) /
                                        ((b.x - a.x) * (b.x - a.x) + (b.y - a.y) * (b.y - a.y)),
                                    0.0, 1.0);
        const Vec2 f{a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)};
        const double d = dist(q.x, q.y, f.x, f.y);
        if (d < best && d > 1) {
          best = d;
          moved = v;
          target = {2 * f.x - q.x, 2 * f.y - q.y};  // the mirror image across the river
        }
      }
    }
    ASSERT_NE(moved, kNone) << "no plain road vertex in tile 0_0";
    p.moved_from = m.points[moved];
    m.points[moved].x = target.x;
    m.points[moved].y = target.y;
    p.moved_to = m.points[moved];

    // 3. A border vertex offset in this tile only (1 m up).
    for (VertexId v = 0; v < m.points.size(); ++v) {
      const auto f = m.points.flags(v);
      if (m.points[v].x == border_x && (f & kPointBorder) &&
          !(f & (kPointCorner | kPointNode | kPointNetwork))) {
        m.points[v].z += 1;
        p.border_vertex = m.points[v];
        for (const Level& lv : m.levels)  // the levels whose keep-set holds it
          p.border_levels +=
              std::find(lv.mesh.origins().begin(), lv.mesh.origins().end(), v) != lv.mesh.origins().end();
        break;
      }
    }
    ASSERT_NE(p.border_vertex.x, 0) << "no plain vertex on the border V_1_0";
  });

  test::rewrite_tile(store, "1_0", [&](TNModel& m) {
    // 4. A lake with a spike: an interior lake vertex 50 m up.
    if (const VertexId v = lake_interior_vertex(m); v != kNone) {
      m.points[v].z += 50;
      p.spike = m.points[v];
    }
    ASSERT_NE(p.spike.x, 0) << "no lake interior vertex in tile 1_0";

    // 5. A self-intersecting river link: two interior vertices of its chain swapped.
    const std::uint32_t rn = network_index(m, "rivers");
    LinkChains& rc = m.levels.back().chains[rn];
    bool done = false;
    for (LinkId l = 0; l < rc.num_links() && !done; ++l) {
      const std::uint32_t b = rc.offsets[l], e = rc.offsets[l + 1];
      if (e - b < 4 || !plain(m, rc.vertices[b + 1]) || !plain(m, rc.vertices[b + 2])) continue;
      std::swap(rc.vertices[b + 1], rc.vertices[b + 2]);
      for (std::uint32_t i = b; i < b + 4; ++i)
        p.self_box.expand(m.points[rc.vertices[i]].x, m.points[rc.vertices[i]].y);
      p.self_link = l;
      done = true;
    }
    ASSERT_TRUE(done) << "no river link of 4 vertices in tile 1_0";
  });

  const QaReport r = inspect_store(store);
  EXPECT_EQ(r.status, "FAIL");
  ASSERT_TRUE(r.first_failure);
  EXPECT_NE(status_line(r).find("FAIL: "), std::string::npos);

  // The uphill step, at the vertex after the lowered one (or the lowered one itself). (The
  // swapped vertices of fault 5 make a small step up in tile 1_0 too.)
  {
    auto fs = of_check(r, "river_uphill");
    std::erase_if(fs, [](const QaFinding& f) { return f.tile != "0_0"; });
    ASSERT_EQ(fs.size(), 1u);
    const QaFinding& f = fs[0];
    EXPECT_EQ(f.severity, QaSeverity::fail);
    EXPECT_EQ(f.tile, "0_0");
    EXPECT_EQ(f.network, "rivers");
    EXPECT_EQ(f.link, p.uphill_link);
    EXPECT_EQ(f.level, 3);
    EXPECT_LE(dist(f.x, f.y, p.uphill_vertex.x, p.uphill_vertex.y), p.uphill_reach + 1e-6);
    EXPECT_GT(f.value, 25.0);
    EXPECT_GE(r.hydrology.uphill_after[3], 1u);
  }
  // The lake spike, at the spike.
  {
    const auto fs = of_check(r, "lake_flat");
    ASSERT_EQ(fs.size(), 1u);
    EXPECT_EQ(fs[0].tile, "1_0");
    EXPECT_DOUBLE_EQ(fs[0].x, p.spike.x);
    EXPECT_DOUBLE_EQ(fs[0].y, p.spike.y);
    EXPECT_NEAR(fs[0].value, 50, 1e-6);
    EXPECT_NEAR(r.hydrology.lake_max_deviation, 50, 1e-6);
  }
  // The road at water level across the river, at the crossing.
  {
    const auto fs = of_check(r, "crossing_without_bridge");
    ASSERT_EQ(fs.size(), 1u);
    EXPECT_EQ(fs[0].tile, "0_0");
    EXPECT_EQ(fs[0].network, "roads");
    EXPECT_LT(dist(fs[0].x, fs[0].y, faulty_->crossing.x, faulty_->crossing.y), 1.0);
  }
  // The self-intersection, inside the swapped vertices' box, on that link.
  {
    const auto fs = of_check(r, "link_self_intersection");
    ASSERT_GE(fs.size(), 1u);
    for (const QaFinding& f : fs) {
      EXPECT_EQ(f.tile, "1_0");
      EXPECT_EQ(f.network, "rivers");
      EXPECT_EQ(f.link, p.self_link);
      EXPECT_EQ(f.level, 3);
      EXPECT_TRUE(p.self_box.inflated(1e-6).contains(f.x, f.y)) << f.message;
    }
    // The swapped chain is no longer a path of edges either.
    bool edge_path = false;
    for (const QaFinding& f : of_check(r, "link_edge_path"))
      edge_path |= f.tile == "1_0" && f.network == "rivers" && f.link == p.self_link;
    EXPECT_TRUE(edge_path);
  }
  // The road moved across the river: a crossing without a node between the two places.
  {
    const auto fs = of_check(r, "link_crossing");
    ASSERT_GE(fs.size(), 1u);
    bool near = false;
    const double reach = dist(p.moved_from.x, p.moved_from.y, p.moved_to.x, p.moved_to.y);
    for (const QaFinding& f : fs) {
      EXPECT_EQ(f.tile, "0_0");
      EXPECT_TRUE(f.network == "roads" || f.network == "rivers") << f.network;
      near |= dist(f.x, f.y, p.moved_to.x, p.moved_to.y) < 2 * reach + 100;
    }
    EXPECT_TRUE(near);
  }
  // The border vertex: one mismatch at every level, at that vertex.
  {
    const auto fs = of_check(r, "border_match");
    ASSERT_GE(p.border_levels, 1u);
    ASSERT_EQ(fs.size(), p.border_levels);
    for (const QaFinding& f : fs) {
      EXPECT_EQ(f.border, "V_1_0");
      EXPECT_DOUBLE_EQ(f.x, p.border_vertex.x);
      EXPECT_DOUBLE_EQ(f.y, p.border_vertex.y);
      EXPECT_EQ(f.value, 1.0);
    }
    std::size_t bad = 0;
    for (const QaBorder& b : r.borders)
      for (const QaBorderLevel& l : b.levels) bad += l.mismatches;
    EXPECT_EQ(bad, p.border_levels);
    // Tile 0_0 no longer matches the border file at those levels either; tile 1_0 does.
    const auto bf = of_check(r, "border_file");
    ASSERT_EQ(bf.size(), 1u);
    EXPECT_EQ(bf[0].tile, "0_0");
    EXPECT_EQ(bf[0].value, static_cast<double>(p.border_levels));
    EXPECT_DOUBLE_EQ(bf[0].x, p.border_vertex.x);
  }
  // No checksum findings: rewrite_tile kept the manifest consistent.
  EXPECT_EQ(r.findings.count("tile_checksum"), 0u);
  EXPECT_EQ(r.findings.count("tile_readable"), 0u);

  // The files: report.json names each fault with its place and says FAIL first.
  const fs::path out = dir_->path() / "faulty_qa";
  QaOptions opt;
  opt.store = store;
  opt.out = out;
  opt.render_width = 400;
  const QaReport written = run_qa(opt);
  EXPECT_EQ(written.status, "FAIL");
  std::ifstream jf(out / "report.json");
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(jf);
  EXPECT_EQ(j.begin().key(), "status");  // the status line at the top
  EXPECT_EQ(j["status"], "FAIL");
  EXPECT_EQ(j["first_failure"]["check"], r.first_failure->check);
  for (const char* check : {"river_uphill", "lake_flat", "crossing_without_bridge", "link_self_intersection",
                            "link_crossing", "border_match"}) {
    bool found = false;
    for (const auto& f : j["findings"])
      if (f["check"] == check) {
        found = true;
        EXPECT_TRUE(f.contains("x") && f.contains("y") && f.contains("tile")) << check;
        EXPECT_EQ(f["severity"], "fail");
      }
    EXPECT_TRUE(found) << check;
  }
  for (const char* file : {"report.html", "render_finest.png", "render_coarsest.png", "render_worst.png",
                           "render_failure.png", "hist_level_0.png"})
    EXPECT_TRUE(fs::exists(out / file)) << file;
  // Every image the page shows is a file beside it.
  std::ifstream hf(out / "report.html");
  const std::string html((std::istreambuf_iterator<char>(hf)), std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("<h1>FAIL</h1>"), std::string::npos);
  const std::regex src("src=\"([^\"]+)\"");
  std::size_t images = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), src); it != std::sregex_iterator();
       ++it, ++images)
    EXPECT_TRUE(fs::exists(out / (*it)[1].str())) << (*it)[1].str();
  EXPECT_GE(images, 7u);
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
}

// Every vertex inside a lake is at its level, not only those with the lake flag: a
// network vertex without it (as the tile border and corner vertices and the river
// vertices in a lake are) 7 m off the level fails lake_flat at it.
TEST_F(QaPlantedFaults, AnyVertexInsideALakeOffItsLevelFails) {
  const fs::path store = dir_->path() / "unflagged";
  fs::copy(clean_->store, store, fs::copy_options::recursive);
  Vec3 moved{};
  test::rewrite_tile(store, "1_0", [&](TNModel& m) {
    if (const VertexId v = lake_interior_vertex(m); v != kNone) {
      m.points.set_flags(v, kPointNetwork);
      m.points[v].z -= 7;
      moved = m.points[v];
    }
    ASSERT_NE(moved.x, 0) << "no lake interior vertex in tile 1_0";
  });
  const QaReport r = inspect_store(store);
  const auto fs = of_check(r, "lake_flat");
  ASSERT_EQ(fs.size(), 1u);
  EXPECT_EQ(fs[0].tile, "1_0");
  EXPECT_DOUBLE_EQ(fs[0].x, moved.x);
  EXPECT_DOUBLE_EQ(fs[0].y, moved.y);
  EXPECT_NEAR(fs[0].value, 7, 1e-6);
}

// A river part runs one way through its nodes: a node raised above both its links (each
// link on its own then looks downhill, read from the node) is a rise where the part
// reaches the node.
TEST_F(QaPlantedFaults, ARiverRisingAtANodeBetweenItsLinksFails) {
  const fs::path store = dir_->path() / "node_rise";
  fs::copy(clean_->store, store, fs::copy_options::recursive);
  const Manifest man = read_manifest(store);
  Vec3 raised{};
  std::string in_tile;
  for (const ManifestTile& t : man.tiles) {
    if (in_tile.size()) break;
    const std::string name = TileKey{t.col, t.row}.name();
    test::rewrite_tile(store, name, [&](TNModel& m) {
      const std::uint32_t rn = network_index(m, "rivers");
      const CurveNetwork& net = m.networks[rn];
      const LinkChains& rc = m.finest().chains[rn];
      for (LinkId l = 0; l + 1 < rc.num_links(); ++l) {
        const auto a = rc.chain(l), b = rc.chain(l + 1);
        if (net.links[l].feature != net.links[l + 1].feature || net.links[l].part != net.links[l + 1].part ||
            a.size() < 2 || b.size() < 2 || a.back() != b.front())
          continue;
        double top = -1e300;
        for (const auto& c : {a, b})
          for (const VertexId v : c) top = std::max(top, m.points[v].z);
        m.points[a.back()].z = top + 25;
        raised = m.points[a.back()];
        in_tile = name;
        return;
      }
    });
  }
  ASSERT_FALSE(in_tile.empty()) << "no river part of two links in any tile";
  const QaReport r = inspect_store(store);
  const auto fs = of_check(r, "river_uphill");
  const auto at_node = std::find_if(fs.begin(), fs.end(), [&](const QaFinding& f) {
    return f.tile == in_tile && f.x == raised.x && f.y == raised.y &&
           f.level == static_cast<int>(man.levels.size()) - 1;
  });
  ASSERT_NE(at_node, fs.end()) << fs.size() << " river_uphill findings, none at the raised node";
  EXPECT_EQ(at_node->severity, QaSeverity::fail);
  EXPECT_GT(at_node->value, 25.0);
}

TEST_F(QaPlantedFaults, ChangedTileFileIsAChecksumFailure) {
  const fs::path store = dir_->path() / "changed";
  fs::copy(clean_->store, store, fs::copy_options::recursive);
  const Manifest m = read_manifest(store);
  const fs::path tile = store / m.tiles[1].file;
  TNModel model = read_tile(tile);
  write_tile(tile, model);  // same model, same bytes: still consistent
  EXPECT_EQ(inspect_store(store).status, "PASS");
  // A different tile, the manifest not updated. (Its size must change: every section of a
  // tile file is a payload followed by its own CRC, so a re-encoded payload of the same
  // length leaves the whole file's CRC-32 unchanged; only the size tells.)
  model.report.warnings.push_back("edited by hand");
  write_tile(tile, model);
  QaReport r = inspect_store(store);
  EXPECT_EQ(r.status, "FAIL");
  ASSERT_TRUE(r.first_failure);
  EXPECT_EQ(r.first_failure->check, "tile_checksum");
  EXPECT_EQ(r.first_failure->tile, (TileKey{m.tiles[1].col, m.tiles[1].row}.name()));
  // A tile that cannot be read at all.
  fs::resize_file(tile, 100);
  r = inspect_store(store);
  EXPECT_EQ(r.findings.count("tile_readable"), 1u);
  EXPECT_EQ(r.tiles, 2u);
}

}  // namespace
}  // namespace tnm
