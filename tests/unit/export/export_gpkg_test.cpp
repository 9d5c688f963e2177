#include <gdal_priv.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <ogrsf_frmts.h>
#include <sys/resource.h>

#include <csignal>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <set>

#include "core/error.hpp"
#include "core/timer.hpp"
#include "export/check_watertight.hpp"
#include "export/exporters.hpp"
#include "export/level_surface.hpp"
#include "export/merge_level.hpp"
#include "export_test_util.hpp"
#include "store/tile_file.hpp"
#include "support/synthetic.hpp"
#include "two_tiles.hpp"
#include "unit/store/tiny_model.hpp"

namespace tnm {
namespace {

using ::testing::HasSubstr;

struct DatasetCloser {
  void operator()(GDALDataset* d) const { GDALClose(d); }
};
using Dataset = std::unique_ptr<GDALDataset, DatasetCloser>;

Dataset open_vector(const std::filesystem::path& p) {
  GDALAllRegister();
  return Dataset(static_cast<GDALDataset*>(
      GDALOpenEx(p.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr)));
}

std::vector<std::string> layer_names(GDALDataset& ds) {
  std::vector<std::string> out;
  for (int i = 0; i < ds.GetLayerCount(); ++i) out.push_back(ds.GetLayer(i)->GetName());
  return out;
}

std::map<std::string, OGRFieldType> field_types(OGRLayer& l) {
  std::map<std::string, OGRFieldType> out;
  OGRFeatureDefn* d = l.GetLayerDefn();
  for (int i = 0; i < d->GetFieldCount(); ++i)
    out[d->GetFieldDefn(i)->GetNameRef()] = d->GetFieldDefn(i)->GetType();
  return out;
}

std::vector<std::unique_ptr<OGRFeature>> features(OGRLayer& l) {
  std::vector<std::unique_ptr<OGRFeature>> out;
  l.ResetReading();
  while (OGRFeature* f = l.GetNextFeature()) out.emplace_back(f);
  return out;
}

void expect_ogrinfo_accepts(const std::filesystem::path& p) {
  if (!std::filesystem::exists("/usr/bin/ogrinfo")) return;  // gdal-bin not installed
  const std::string cmd = "/usr/bin/ogrinfo -so -al '" + p.string() + "' > /dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

class ExportGpkg : public test::ExportDir {};

TEST_F(ExportGpkg, TinyModelLayersFieldsAndGeometry) {
  const TNModel m = test::tiny_model();
  const auto out = dir_ / "tiny.gpkg";
  export_gpkg(m, {1, {}}, out);
  EXPECT_THAT(files(), ::testing::ElementsAre("tiny.gpkg"));  // no temp, no journal
  expect_ogrinfo_accepts(out);
  Dataset ds = open_vector(out);
  ASSERT_TRUE(ds);
  EXPECT_THAT(layer_names(*ds),
              ::testing::UnorderedElementsAre("terrain", "rivers", "lakes", "roads", "nodes", "bridges"));

  OGRSpatialReference utm33;
  utm33.importFromEPSG(32633);
  for (OGRLayer* l : ds->GetLayers()) {
    ASSERT_NE(l->GetSpatialRef(), nullptr) << l->GetName();
    EXPECT_TRUE(l->GetSpatialRef()->IsSame(&utm33)) << l->GetName();
  }

  // terrain: one Polygon Z per triangle of level 1.
  OGRLayer* terrain = ds->GetLayerByName("terrain");
  EXPECT_EQ(terrain->GetGeomType(), wkbPolygon25D);
  EXPECT_EQ(terrain->GetFeatureCount(), 24);
  EXPECT_EQ(field_types(*terrain),
            (std::map<std::string, OGRFieldType>{{"level", OFTInteger}, {"triangle", OFTInteger}}));
  const LevelSurface s = level_surface(m, 1);
  for (const auto& f : features(*terrain)) {
    EXPECT_EQ(f->GetFieldAsInteger("level"), 1);
    const int t = f->GetFieldAsInteger("triangle");
    ASSERT_TRUE(t >= 0 && t < 24);
    const auto* ring = f->GetGeometryRef()->toPolygon()->getExteriorRing();
    ASSERT_EQ(ring->getNumPoints(), 4);
    for (int i = 0; i < 4; ++i) {
      const Vec3& v = s.vertices[s.triangles[t][i % 3]];
      EXPECT_EQ(Vec3(ring->getX(i), ring->getY(i), ring->getZ(i)), v) << "triangle " << t << " corner " << i;
    }
  }

  // rivers: two links with the input attributes, typed.
  OGRLayer* rivers = ds->GetLayerByName("rivers");
  EXPECT_EQ(rivers->GetGeomType(), wkbLineString25D);
  EXPECT_EQ(rivers->GetFeatureCount(), 2);
  EXPECT_EQ(field_types(*rivers), (std::map<std::string, OGRFieldType>{{"link_id", OFTInteger},
                                                                       {"from_node", OFTInteger},
                                                                       {"to_node", OFTInteger},
                                                                       {"feature", OFTInteger64},
                                                                       {"part", OFTInteger},
                                                                       {"name", OFTString},
                                                                       {"width", OFTReal},
                                                                       {"strahler", OFTInteger64}}));
  const auto rf = features(*rivers);
  ASSERT_EQ(rf.size(), 2u);
  EXPECT_EQ(rf[0]->GetFieldAsInteger("link_id"), 0);
  EXPECT_EQ(rf[0]->GetFieldAsInteger("to_node"), 1);
  EXPECT_EQ(rf[0]->GetFieldAsInteger64("feature"), 17);
  EXPECT_STREQ(rf[0]->GetFieldAsString("name"), "Elbe");
  EXPECT_DOUBLE_EQ(rf[0]->GetFieldAsDouble("width"), 12.5);
  EXPECT_EQ(rf[0]->GetFieldAsInteger64("strahler"), 3);
  EXPECT_TRUE(rf[1]->IsFieldNull(rf[1]->GetFieldIndex("width")));  // empty value -> NULL
  EXPECT_EQ(rf[1]->GetFieldAsInteger("part"), 1);
  // Link 0 runs 5-6-7-8 at level 1 (grid ids).
  const auto* line = rf[0]->GetGeometryRef()->toLineString();
  ASSERT_EQ(line->getNumPoints(), 4);
  const std::uint32_t grid[] = {5, 6, 7, 8};
  for (int i = 0; i < 4; ++i) {
    const Vec3& p = m.points[test::tiny_vertex(grid[i])];
    EXPECT_EQ(Vec3(line->getX(i), line->getY(i), line->getZ(i)), p);
  }

  // roads: the line reaches the bridge node at the deck z; 64-bit feature ids survive.
  OGRLayer* roads = ds->GetLayerByName("roads");
  const auto rd = features(*roads);
  ASSERT_EQ(rd.size(), 2u);
  EXPECT_EQ(rd[0]->GetFieldAsInteger64("feature"), 9000000001LL);
  EXPECT_STREQ(rd[1]->GetFieldAsString("ref"), "B96 \"Nord\"");
  EXPECT_EQ(rd[1]->GetFieldAsInteger64("lanes"), 4);
  const auto* road0 = rd[0]->GetGeometryRef()->toLineString();
  ASSERT_EQ(road0->getNumPoints(), 2);
  EXPECT_EQ(road0->getZ(0), m.points[test::tiny_vertex(3)].z);
  EXPECT_EQ(road0->getZ(1), 108.5);
  EXPECT_EQ(rd[1]->GetGeometryRef()->toLineString()->getZ(0), 108.5);

  OGRLayer* lakes = ds->GetLayerByName("lakes");
  EXPECT_EQ(lakes->GetFeatureCount(), 1);
  const auto lk = features(*lakes);
  EXPECT_TRUE(lk[0]->GetGeometryRef()->toLineString()->get_IsClosed());
  EXPECT_DOUBLE_EQ(lk[0]->GetFieldAsDouble("hoh"), 101.5);

  // nodes: 3 + 1 + 3, own_z NULL unless set, z at own_z when set.
  OGRLayer* nodes = ds->GetLayerByName("nodes");
  EXPECT_EQ(nodes->GetGeomType(), wkbPoint25D);
  EXPECT_EQ(nodes->GetFeatureCount(), 7);
  EXPECT_EQ(field_types(*nodes),
            (std::map<std::string, OGRFieldType>{
                {"network", OFTString}, {"node_id", OFTInteger}, {"kind", OFTString}, {"own_z", OFTReal}}));
  int with_own_z = 0;
  for (const auto& f : features(*nodes)) {
    const auto* p = f->GetGeometryRef()->toPoint();
    const bool has = !f->IsFieldNull(f->GetFieldIndex("own_z"));
    if (has) {
      ++with_own_z;
      EXPECT_STREQ(f->GetFieldAsString("network"), "roads");
      EXPECT_STREQ(f->GetFieldAsString("kind"), "bridge");
      EXPECT_EQ(p->getZ(), 108.5);
    } else {
      const std::string net = f->GetFieldAsString("network");
      const int id = f->GetFieldAsInteger("node_id");
      const std::size_t n = net == "rivers" ? 0 : net == "lakes" ? 1 : 2;
      EXPECT_EQ(p->getZ(), m.points[m.networks[n].nodes[id].vertex].z) << net << " " << id;
    }
  }
  EXPECT_EQ(with_own_z, 1);

  OGRLayer* bridges = ds->GetLayerByName("bridges");
  EXPECT_EQ(bridges->GetGeomType(), wkbPoint25D);
  const auto br = features(*bridges);
  ASSERT_EQ(br.size(), 1u);
  EXPECT_STREQ(br[0]->GetFieldAsString("upper_network"), "roads");
  EXPECT_EQ(br[0]->GetFieldAsInteger("upper_node"), 1);
  EXPECT_STREQ(br[0]->GetFieldAsString("lower_network"), "rivers");
  EXPECT_EQ(br[0]->GetFieldAsInteger("lower_node"), 1);
  EXPECT_EQ(br[0]->GetFieldAsDouble("deck_z"), 108.5);
  EXPECT_EQ(br[0]->GetFieldAsDouble("water_z"), test::tiny_z(3, 1));
  const auto* bp = br[0]->GetGeometryRef()->toPoint();
  EXPECT_EQ(bp->getX(), m.points[test::tiny_vertex(8)].x);
  EXPECT_EQ(bp->getZ(), 108.5);
}

TEST_F(ExportGpkg, CoarseLevelHasShorterChainsAndFewerTriangles) {
  const TNModel m = test::tiny_model();
  const auto out = dir_ / "coarse.gpkg";
  export_gpkg(m, {0, {}}, out);
  Dataset ds = open_vector(out);
  ASSERT_TRUE(ds);
  EXPECT_EQ(ds->GetLayerByName("terrain")->GetFeatureCount(), 18);
  const auto rf = features(*ds->GetLayerByName("rivers"));
  EXPECT_EQ(rf[0]->GetGeometryRef()->toLineString()->getNumPoints(), 3);  // 5-7-8
  EXPECT_EQ(rf[0]->GetFieldAsInteger("link_id"), 0);                      // ids as at level 1
  for (const auto& f : features(*ds->GetLayerByName("terrain"))) EXPECT_EQ(f->GetFieldAsInteger("level"), 0);
}

TEST_F(ExportGpkg, NetworkFilter) {
  const TNModel m = test::tiny_model();
  const auto out = dir_ / "roads.gpkg";
  export_gpkg(m, {1, {"roads"}}, out);
  Dataset ds = open_vector(out);
  ASSERT_TRUE(ds);
  EXPECT_THAT(layer_names(*ds), ::testing::UnorderedElementsAre("terrain", "roads", "nodes", "bridges"));
  EXPECT_EQ(ds->GetLayerByName("nodes")->GetFeatureCount(), 3);
  EXPECT_EQ(ds->GetLayerByName("bridges")->GetFeatureCount(), 1);  // its upper network is selected
  ds.reset();
  export_gpkg(m, {1, {"lakes"}}, out);  // replaces the file
  ds = open_vector(out);
  EXPECT_THAT(layer_names(*ds), ::testing::UnorderedElementsAre("terrain", "lakes", "nodes", "bridges"));
  EXPECT_EQ(ds->GetLayerByName("bridges")->GetFeatureCount(), 0);
  ds.reset();

  EXPECT_EQ(test::error_of<ConfigError>([&] {
              export_gpkg(m, {1, {"roads", "canals"}}, dir_ / "x.gpkg");
            }),
            "export: unknown network 'canals' (available: rivers, lakes, roads)");
  EXPECT_THAT(files(), ::testing::ElementsAre("roads.gpkg"));
}

TEST_F(ExportGpkg, ClashingNamesAreHandled) {
  TNModel m = test::tiny_model();
  m.networks[1].name = "Nodes";
  EXPECT_THAT(test::error_of<ConfigError>([&] { export_gpkg(m, {}, dir_ / "x.gpkg"); }),
              HasSubstr("network name 'Nodes' cannot be a layer name"));
  // An input field named like a fixed column is renamed, not lost.
  m = test::tiny_model();
  m.networks[0].fields[0].name = "FID";
  m.networks[0].fields[1].name = "link_id";
  const auto out = dir_ / "x.gpkg";
  export_gpkg(m, {1, {"rivers"}}, out);
  Dataset ds = open_vector(out);
  const auto types = field_types(*ds->GetLayerByName("rivers"));
  EXPECT_EQ(types.count("FID_2"), 1u);
  EXPECT_EQ(types.count("link_id_2"), 1u);
  EXPECT_STREQ(features(*ds->GetLayerByName("rivers"))[0]->GetFieldAsString("FID_2"), "Elbe");
}

TEST_F(ExportGpkg, FailureLeavesNothingBehind) {
  const TNModel m = test::tiny_model();
  const auto blocker = dir_ / "file";
  { std::ofstream(blocker) << "x"; }
  EXPECT_THAT(test::error_of<RuntimeError>([&] { export_gpkg(m, {}, blocker / "x.gpkg"); }),
              HasSubstr((blocker / "x.gpkg").string() + ": cannot create"));
  EXPECT_THAT(files(), ::testing::ElementsAre("file"));
}

// A one-level grid model of (n-1)^2 * 2 triangles in UTM 33N, no networks.
TNModel grid_model(int n) {
  const auto grid = test::fractal_grid(n, n, 5.0, 11);
  TNModel m;
  m.crs_wkt = test::tiny_model().crs_wkt;
  for (const auto& p : grid.posts()) m.points.add({p.x + 500000, p.y + 5200000, p.z}, kPointTerrain);
  Level lv;
  for (int r = 0; r + 1 < grid.rows; ++r)
    for (int c = 0; c + 1 < grid.cols; ++c) {
      const VertexId a = r * grid.cols + c, b = a + 1, d = a + grid.cols, e = d + 1;
      lv.mesh.add_triangle(a, b, e);
      lv.mesh.add_triangle(a, e, d);
    }
  m.levels = {lv};
  return m;
}

// A write that fails half-way (the file size limit, which fails like a full disk) throws,
// removes the temp file and its journal, and keeps the previous export.
TEST_F(ExportGpkg, FailedWriteKeepsTheOldFile) {
  const TNModel m = grid_model(120);
  const auto out = dir_ / "big.gpkg";
  { std::ofstream(out) << "previous export"; }
  struct rlimit old_limit {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old_limit;
  small.rlim_cur = 512 * 1024;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const std::string msg = test::error_of<RuntimeError>([&] { export_gpkg(m, {}, out); });
  ::setrlimit(RLIMIT_FSIZE, &old_limit);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_THAT(msg, HasSubstr(out.string() + ": "));
  std::ifstream in(out);
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "previous export");
  EXPECT_THAT(files(), ::testing::ElementsAre("big.gpkg"));
}

// 100k triangles: checks that the per-layer transactions keep the export fast.
TEST_F(ExportGpkg, HundredThousandTriangles) {
  const TNModel m = grid_model(225);
  const Level& lv = m.levels[0];
  const auto out = dir_ / "big.gpkg";
  Timer t;
  export_gpkg(m, {}, out);
  const double gpkg_s = t.seconds();
  t.reset();
  export_ply(m, {}, dir_ / "big.ply");
  const double ply_s = t.seconds();
  t.reset();
  export_obj(m, {}, dir_ / "big.obj");
  const double obj_s = t.seconds();
  std::printf("[ measure  ] %zu triangles: gpkg %.2f s, ply %.3f s, obj %.3f s\n", lv.mesh.num_triangles(),
              gpkg_s, ply_s, obj_s);
  EXPECT_LT(gpkg_s, 15.0);
  Dataset ds = open_vector(out);
  ASSERT_TRUE(ds);
  EXPECT_EQ(ds->GetLayerByName("terrain")->GetFeatureCount(), 100352);
}

// Real data: the Maunga Whau height grid (../shared/data/volcano_dem.tif) as a one-level
// model with no networks and whatever CRS the file has.
TEST_F(ExportGpkg, VolcanoDemRealData) {
  const std::string path = std::string(TNM_SHARED_DATA) + "/volcano_dem.tif";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found";
  GDALAllRegister();
  Dataset src(static_cast<GDALDataset*>(GDALOpenEx(path.c_str(), GDAL_OF_RASTER, nullptr, nullptr, nullptr)));
  ASSERT_TRUE(src);
  const int cols = src->GetRasterXSize(), rows = src->GetRasterYSize();
  double gt[6] = {0, 1, 0, 0, 0, 1};
  src->GetGeoTransform(gt);
  std::vector<double> z(static_cast<std::size_t>(cols) * rows);
  ASSERT_EQ(
      src->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, cols, rows, z.data(), cols, rows, GDT_Float64, 0, 0),
      CE_None);
  TNModel m;
  m.crs_wkt = src->GetProjectionRef() ? src->GetProjectionRef() : "";
  // Points south to north so that the cell triangles below are counter-clockwise.
  const bool north_up = gt[5] < 0;
  for (int r = 0; r < rows; ++r) {
    const int rr = north_up ? rows - 1 - r : r;
    for (int c = 0; c < cols; ++c)
      m.points.add({gt[0] + (c + 0.5) * gt[1], gt[3] + (rr + 0.5) * gt[5], z[std::size_t(rr) * cols + c]},
                   kPointTerrain);
  }
  Level lv;
  for (int r = 0; r + 1 < rows; ++r)
    for (int c = 0; c + 1 < cols; ++c) {
      const VertexId a = r * cols + c, b = a + 1, d = a + cols, e = d + 1;
      lv.mesh.add_triangle(a, b, e);
      lv.mesh.add_triangle(a, e, d);
    }
  lv.mesh.build_twins();
  m.levels = {lv};
  ASSERT_THAT(check_mesh(lv.mesh, m.points), ::testing::IsEmpty());
  const auto out = dir_ / "volcano.gpkg";
  export_gpkg(m, {}, out);
  expect_ogrinfo_accepts(out);
  Dataset ds = open_vector(out);
  ASSERT_TRUE(ds);
  EXPECT_THAT(layer_names(*ds), ::testing::UnorderedElementsAre("terrain", "nodes", "bridges"));
  OGRLayer* terrain = ds->GetLayerByName("terrain");
  EXPECT_EQ(terrain->GetFeatureCount(), 2 * (cols - 1) * (rows - 1));
  OGREnvelope3D env;
  ASSERT_EQ(terrain->GetExtent(&env), OGRERR_NONE);
  // The heights of Maunga Whau: 94 .. 195 m in the R dataset.
  double zmin = 1e9, zmax = -1e9;
  for (const auto& f : features(*terrain)) {
    const auto* ring = f->GetGeometryRef()->toPolygon()->getExteriorRing();
    for (int i = 0; i < 3; ++i) {
      zmin = std::min(zmin, ring->getZ(i));
      zmax = std::max(zmax, ring->getZ(i));
    }
  }
  EXPECT_EQ(zmin, 94);
  EXPECT_EQ(zmax, 195);
  export_ply(m, {}, dir_ / "volcano.ply");
  EXPECT_GT(std::filesystem::file_size(dir_ / "volcano.ply"), 24u * cols * rows);
}

// The two tiles of two_tiles.hpp with their river (cut at the border V_1_0) and the
// east tile's road over the river.
TEST_F(ExportGpkg, TwoTilesMergeTerrainAndTagNetworksWithTheirTile) {
  const auto tiles = test::network_tiles();
  for (const TNModel& m : tiles) ASSERT_THAT(check_links(m, 0), ::testing::IsEmpty());
  write_tile(dir_ / "0_0.tnt", tiles[0]);
  write_tile(dir_ / "1_0.tnt", tiles[1]);
  const auto out = dir_ / "merged.gpkg";
  export_gpkg(std::vector<std::filesystem::path>{dir_ / "0_0.tnt", dir_ / "1_0.tnt"}, {}, out);
  EXPECT_THAT(files(), ::testing::ElementsAre("0_0.tnt", "1_0.tnt", "merged.gpkg"));
  expect_ogrinfo_accepts(out);
  Dataset ds = open_vector(out);
  ASSERT_TRUE(ds);
  EXPECT_THAT(layer_names(*ds),
              ::testing::UnorderedElementsAre("terrain", "rivers", "roads", "nodes", "bridges"));

  // terrain: the merged surface, 16 triangles over 15 welded posts.
  OGRLayer* terrain = ds->GetLayerByName("terrain");
  EXPECT_EQ(terrain->GetFeatureCount(), 16);
  const LevelSurface s = merge_level({&tiles[0], &tiles[1]}, 0);
  std::set<std::array<double, 3>> corners;
  for (const auto& f : features(*terrain)) {
    const int t = f->GetFieldAsInteger("triangle");
    ASSERT_TRUE(t >= 0 && t < 16);
    const auto* ring = f->GetGeometryRef()->toPolygon()->getExteriorRing();
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(Vec3(ring->getX(i), ring->getY(i), ring->getZ(i)), s.vertices[s.triangles[t][i]]);
      corners.insert({ring->getX(i), ring->getY(i), ring->getZ(i)});
    }
  }
  EXPECT_EQ(corners.size(), 15u);

  // rivers: one feature per tile piece, tagged with the tile, ids per tile.
  OGRLayer* rivers = ds->GetLayerByName("rivers");
  EXPECT_EQ(field_types(*rivers), (std::map<std::string, OGRFieldType>{{"tile", OFTString},
                                                                       {"link_id", OFTInteger},
                                                                       {"from_node", OFTInteger},
                                                                       {"to_node", OFTInteger},
                                                                       {"feature", OFTInteger64},
                                                                       {"part", OFTInteger},
                                                                       {"name", OFTString},
                                                                       {"width", OFTReal}}));
  EXPECT_EQ(rivers->GetLayerDefn()->GetFieldDefn(0)->GetNameRef(), std::string("tile"));
  const auto rf = features(*rivers);
  ASSERT_EQ(rf.size(), 3u);
  EXPECT_STREQ(rf[0]->GetFieldAsString("tile"), "0_0");
  EXPECT_STREQ(rf[1]->GetFieldAsString("tile"), "1_0");
  EXPECT_STREQ(rf[2]->GetFieldAsString("tile"), "1_0");
  EXPECT_EQ(rf[0]->GetFieldAsInteger("link_id"), 0);
  EXPECT_EQ(rf[1]->GetFieldAsInteger("link_id"), 0);
  EXPECT_EQ(rf[2]->GetFieldAsInteger("link_id"), 1);
  EXPECT_EQ(rf[2]->GetFieldAsInteger("part"), 2);
  EXPECT_EQ(rf[0]->GetFieldAsInteger64("feature"), 7);
  EXPECT_TRUE(rf[2]->IsFieldNull(rf[2]->GetFieldIndex("width")));  // "x" is not a real number
  // The pieces meet at the border post, bit for bit.
  const auto* west = rf[0]->GetGeometryRef()->toLineString();
  const auto* east = rf[1]->GetGeometryRef()->toLineString();
  ASSERT_EQ(west->getNumPoints(), 3);
  const Vec3 border = test::two_post(2, 1);
  EXPECT_EQ(Vec3(west->getX(2), west->getY(2), west->getZ(2)), border);
  EXPECT_EQ(Vec3(east->getX(0), east->getY(0), east->getZ(0)), border);

  // roads: only the east tile has links; its bridge end takes the deck z.
  const auto rd = features(*ds->GetLayerByName("roads"));
  ASSERT_EQ(rd.size(), 2u);
  for (const auto& f : rd) EXPECT_STREQ(f->GetFieldAsString("tile"), "1_0");
  EXPECT_EQ(rd[0]->GetGeometryRef()->toLineString()->getZ(1), 112.5);

  // nodes: 2 + 3 river nodes and 3 road nodes; the border node once per tile.
  OGRLayer* nodes = ds->GetLayerByName("nodes");
  EXPECT_EQ(field_types(*nodes), (std::map<std::string, OGRFieldType>{{"tile", OFTString},
                                                                      {"network", OFTString},
                                                                      {"node_id", OFTInteger},
                                                                      {"kind", OFTString},
                                                                      {"own_z", OFTReal}}));
  EXPECT_EQ(nodes->GetFeatureCount(), 8);
  std::vector<std::string> border_tiles;
  for (const auto& f : features(*nodes)) {
    if (std::string(f->GetFieldAsString("kind")) != "border") continue;
    border_tiles.push_back(f->GetFieldAsString("tile"));
    const auto* p = f->GetGeometryRef()->toPoint();
    EXPECT_EQ(Vec3(p->getX(), p->getY(), p->getZ()), border);
  }
  EXPECT_THAT(border_tiles, ::testing::ElementsAre("0_0", "1_0"));

  const auto br = features(*ds->GetLayerByName("bridges"));
  ASSERT_EQ(br.size(), 1u);
  EXPECT_STREQ(br[0]->GetFieldAsString("tile"), "1_0");
  EXPECT_STREQ(br[0]->GetFieldAsString("upper_network"), "roads");
  EXPECT_EQ(br[0]->GetFieldAsDouble("deck_z"), 112.5);
}

TEST_F(ExportGpkg, TilesNamedInMemoryAndSchemaChecks) {
  auto tiles = test::network_tiles();
  const auto out = dir_ / "m.gpkg";
  export_gpkg(tiles_from_models({&tiles[0], &tiles[1]}, {"4_2", "5_2"}), {0, {"rivers"}}, out);
  {
    Dataset ds = open_vector(out);
    ASSERT_TRUE(ds);
    EXPECT_THAT(layer_names(*ds), ::testing::UnorderedElementsAre("terrain", "rivers", "nodes", "bridges"));
    const auto rf = features(*ds->GetLayerByName("rivers"));
    ASSERT_EQ(rf.size(), 3u);
    EXPECT_STREQ(rf[2]->GetFieldAsString("tile"), "5_2");
    EXPECT_EQ(ds->GetLayerByName("nodes")->GetFeatureCount(), 5);
    EXPECT_EQ(ds->GetLayerByName("bridges")->GetFeatureCount(), 1);  // lower network selected
  }
  // A field named "tile" is renamed in a tiled export.
  auto renamed = tiles;
  for (TNModel& m : renamed) m.networks[0].fields[0].name = "Tile";
  export_gpkg(tiles_from_models({&renamed[0], &renamed[1]}, {"0_0", "1_0"}), {}, out);
  {
    Dataset ds = open_vector(out);
    EXPECT_EQ(field_types(*ds->GetLayerByName("rivers")).count("Tile_2"), 1u);
  }
  // Tiles that disagree on the networks, the CRS or the level are refused, naming the
  // tile; the previous file stays.
  auto other = tiles;
  other[1].networks[1].name = "rail";
  EXPECT_THAT(
      test::error_of<RuntimeError>([&] {
        export_gpkg(tiles_from_models({&other[0], &other[1]}, {"0_0", "1_0"}), {}, out);
      }),
      HasSubstr("export: tile 1_0: its networks differ from tile 0_0's (network 1 is 'rail' instead of "
                "'roads')"));
  other = tiles;
  other[1].networks[0].fields.pop_back();
  for (Link& l : other[1].networks[0].links) l.values.pop_back();
  EXPECT_THAT(test::error_of<RuntimeError>([&] {
                export_gpkg(tiles_from_models({&other[0], &other[1]}, {"0_0", "1_0"}), {}, out);
              }),
              HasSubstr("network rivers has other attribute fields"));
  other = tiles;
  other[1].crs_wkt = "LOCAL_CS[\"elsewhere\"]";
  EXPECT_THAT(test::error_of<RuntimeError>([&] {
                export_gpkg(tiles_from_models({&other[0], &other[1]}, {"0_0", "1_0"}), {}, out);
              }),
              HasSubstr("tile 1_0 has a different CRS than tile 0_0"));
  EXPECT_THAT(test::error_of<ConfigError>([&] {
                export_gpkg(tiles_from_models({&tiles[0], &tiles[1]}, {"0_0", "1_0"}), {1, {}}, out);
              }),
              HasSubstr("export: tile 0_0: level 1 does not exist"));
  EXPECT_THAT(test::error_of<ConfigError>([&] { export_gpkg(std::vector<const TNModel*>{}, {}, out); }),
              HasSubstr("export: no tiles to export"));
  EXPECT_THAT(files(), ::testing::ElementsAre("m.gpkg"));
  Dataset ds = open_vector(out);
  ASSERT_TRUE(ds);
  EXPECT_EQ(ds->GetLayerByName("terrain")->GetFeatureCount(), 16);
}

}  // namespace
}  // namespace tnm
