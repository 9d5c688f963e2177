// The LevelExtract writers read back: LandXML (GDAL's XML parser), GeoTIFF (GDAL raster:
// geotransform, CRS, exact values, nodata), GeoJSON (JSON and OGR), GeoPackage and PLY
// after reprojection, and reprojection itself.
#include "export/extract_writers.hpp"

#include <cpl_minixml.h>
#include <gdal_priv.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <ogrsf_frmts.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "clip_test_util.hpp"
#include "core/error.hpp"
#include "export/check_watertight.hpp"
#include "export/reproject.hpp"
#include "export_test_util.hpp"
#include "grid_tiles.hpp"
#include "io/crs.hpp"
#include "ply_reader.hpp"
#include "two_tiles.hpp"

namespace tnm {
namespace {

using ::testing::HasSubstr;

std::string utm33() { return resolve_crs("EPSG:32633", "test"); }

std::vector<TNModel> utm_tiles(int n = 16) {
  std::vector<TNModel> t;
  for (int i = 0; i < 2; ++i) {
    t.push_back(test::grid_tile(i, n));
    t.back().crs_wkt = utm33();
  }
  return t;
}

LevelExtract extract_of(const std::vector<TNModel>& t, std::size_t level, const Aoi* aoi = nullptr) {
  ExtractOptions o;
  o.level = level;
  o.aoi = aoi;
  return extract_level(tiles_from_models({&t[0], &t[1]}, {"0_0", "1_0"}), o);
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct XmlFree {
  void operator()(CPLXMLNode* n) const { CPLDestroyXMLNode(n); }
};
using Xml = std::unique_ptr<CPLXMLNode, XmlFree>;

std::vector<const CPLXMLNode*> children(const CPLXMLNode* n, const char* name) {
  std::vector<const CPLXMLNode*> out;
  for (const CPLXMLNode* c = n ? n->psChild : nullptr; c; c = c->psNext)
    if (c->eType == CXT_Element && std::string(c->pszValue) == name) out.push_back(c);
  return out;
}

class ExtractWriters : public test::ExportDir {};

TEST_F(ExtractWriters, LandXmlIsValidXmlWithPointsFacesAndBreaklines) {
  auto t = test::network_tiles();
  t[0].networks[1].name = t[1].networks[1].name = "roads & <paths>";
  for (auto& m : t) m.crs_wkt = utm33();
  ExtractOptions o;
  const LevelExtract x = extract_level(tiles_from_models({&t[0], &t[1]}, {"0_0", "1_0"}), o);
  const auto out = dir_ / "s.xml";
  write_landxml(x, out);
  EXPECT_THAT(files(), ::testing::ElementsAre("s.xml"));
  const std::string text = slurp(out);
  EXPECT_THAT(text, HasSubstr("roads &amp; &lt;paths&gt; 1_0 0"));
  Xml root(CPLParseXMLString(text.c_str()));
  ASSERT_TRUE(root) << "not well-formed XML";
  const CPLXMLNode* lx = CPLGetXMLNode(root.get(), "=LandXML");
  ASSERT_TRUE(lx);
  EXPECT_STREQ(CPLGetXMLValue(lx, "xmlns", ""), "http://www.landxml.org/schema/LandXML-1.2");
  EXPECT_STREQ(CPLGetXMLValue(lx, "version", ""), "1.2");
  EXPECT_STRNE(CPLGetXMLValue(lx, "date", ""), "");
  EXPECT_STREQ(CPLGetXMLValue(lx, "Units.Metric.linearUnit", ""), "meter");
  EXPECT_THAT(CPLGetXMLValue(lx, "CoordinateSystem.ogcWktCode", ""), HasSubstr("UTM zone 33N"));
  const CPLXMLNode* surf = CPLGetXMLNode(lx, "Surfaces.Surface");
  ASSERT_TRUE(surf);
  const auto pts = children(CPLGetXMLNode(surf, "Definition.Pnts"), "P");
  const auto faces = children(CPLGetXMLNode(surf, "Definition.Faces"), "F");
  ASSERT_EQ(pts.size(), x.surface.vertices.size());
  ASSERT_EQ(faces.size(), x.surface.triangles.size());
  EXPECT_STREQ(CPLGetXMLValue(CPLGetXMLNode(surf, "Definition"), "surfType", ""), "TIN");
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_EQ(std::stoul(CPLGetXMLValue(pts[i], "id", "0")), i + 1);
    // "northing easting elevation", round-tripping every double.
    std::istringstream in(CPLGetXMLValue(pts[i], "", ""));
    double n, e, z;
    in >> n >> e >> z;
    EXPECT_EQ(Vec3(e, n, z), x.surface.vertices[i]);
  }
  for (std::size_t i = 0; i < faces.size(); ++i) {
    std::istringstream in(CPLGetXMLValue(faces[i], "", ""));
    std::uint32_t a, b, c;
    in >> a >> b >> c;
    EXPECT_EQ((std::array<std::uint32_t, 3>{a - 1, b - 1, c - 1}), x.surface.triangles[i]);
  }
  const auto br = children(CPLGetXMLNode(surf, "SourceData.Breaklines"), "Breakline");
  EXPECT_EQ(br.size(), 5u);  // 3 river links, 2 road links
  EXPECT_STREQ(CPLGetXMLValue(br[0], "brkType", ""), "standard");
  EXPECT_STREQ(CPLGetXMLValue(br[0], "name", ""), "rivers 0_0 0");
  // An empty surface has no valid LandXML.
  LevelExtract empty = x;
  empty.surface = {};
  EXPECT_THAT(test::error_of<ConfigError>([&] { write_landxml(empty, dir_ / "e.xml"); }), HasSubstr("empty"));
}

struct DsClose {
  void operator()(GDALDataset* d) const { GDALClose(d); }
};
using Ds = std::unique_ptr<GDALDataset, DsClose>;

TEST_F(ExtractWriters, GeoTiffInterpolatesEachTriangleExactlyWithNodataOutside) {
  const auto t = utm_tiles();
  // A star-shaped AOI so the raster has nodata inside its bounds, clipped at level 0.
  const double X = test::kGridX0, Y = test::kGridY0;
  const Aoi aoi = Aoi::polygon({{{X + 20, Y + 10},
                                 {X + 300, Y + 30},
                                 {X + 170, Y + 70},
                                 {X + 290, Y + 150},
                                 {X + 30, Y + 140},
                                 {X + 100, Y + 75}}});
  const LevelExtract x = extract_of(t, 0, &aoi);
  const auto out = dir_ / "l0.tif";
  const double R = 0.5;  // 560 x 280 px: tiled, two strips of 256 rows
  write_geotiff(x, {R}, out);
  EXPECT_THAT(files(), ::testing::ElementsAre("l0.tif"));
  GDALAllRegister();
  Ds ds(static_cast<GDALDataset*>(GDALOpen(out.c_str(), GA_ReadOnly)));
  ASSERT_TRUE(ds);
  double gt[6];
  ASSERT_EQ(ds->GetGeoTransform(gt), CE_None);
  EXPECT_EQ(gt[0], std::floor((X + 20) / R) * R);
  EXPECT_EQ(gt[3], std::ceil((Y + 150) / R) * R);
  EXPECT_EQ(gt[1], R);
  EXPECT_EQ(gt[5], -R);
  EXPECT_EQ(ds->GetRasterXSize(), static_cast<int>(std::round((std::ceil((X + 300) / R) * R - gt[0]) / R)));
  const OGRSpatialReference* srs = ds->GetSpatialRef();
  ASSERT_TRUE(srs);
  EXPECT_STREQ(srs->GetAuthorityCode(nullptr), "32633");
  GDALRasterBand* band = ds->GetRasterBand(1);
  EXPECT_EQ(band->GetRasterDataType(), GDT_Float32);
  int has_nodata = 0;
  EXPECT_EQ(band->GetNoDataValue(&has_nodata), -9999.0);
  EXPECT_TRUE(has_nodata);
  int bx, by;
  band->GetBlockSize(&bx, &by);
  EXPECT_EQ(bx, 256);
  EXPECT_STREQ(ds->GetMetadataItem("COMPRESSION", "IMAGE_STRUCTURE"), "DEFLATE");
  const int w = ds->GetRasterXSize(), h = ds->GetRasterYSize();
  std::vector<float> px(static_cast<std::size_t>(w) * h);
  ASSERT_EQ(band->RasterIO(GF_Read, 0, 0, w, h, px.data(), w, h, GDT_Float32, 0, 0), CE_None);
  const test::Locator on(x.surface);
  std::size_t inside = 0, outside = 0;
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const Vec2 p{gt[0] + (c + 0.5) * R, gt[3] - (r + 0.5) * R};
      const float v = px[static_cast<std::size_t>(r) * w + c];
      const auto z = on.z(p, 1e-12);
      const auto z_loose = on.z(p, 1e-6);
      if (z) {
        ASSERT_NE(v, -9999.0f) << r << " " << c;
        EXPECT_NEAR(v, *z, 1e-4);
        ++inside;
      } else if (!z_loose) {
        ASSERT_EQ(v, -9999.0f) << r << " " << c;
        ++outside;
      }
    }
  EXPECT_GT(inside, 30000u);
  EXPECT_GT(outside, 30000u);
  EXPECT_THAT(test::error_of<ConfigError>([&] { write_geotiff(x, {0}, dir_ / "x.tif"); }),
              HasSubstr("resolution"));
}

TEST_F(ExtractWriters, GeoJsonHasLinksAndNodesWithTheirProperties) {
  const auto t = test::network_tiles();
  ExtractOptions o;
  const LevelExtract x = extract_level(tiles_from_models({&t[0], &t[1]}, {"0_0", "1_0"}), o);
  const auto out = dir_ / "n.geojson";
  write_geojson(x, out);
  const nlohmann::json j = nlohmann::json::parse(slurp(out));
  EXPECT_EQ(j["type"], "FeatureCollection");
  EXPECT_FALSE(j.contains("crs"));  // the tiles' local CRS has no EPSG code
  std::size_t lines = 0, points = 0;
  for (const auto& f : j["features"]) {
    const std::string type = f["geometry"]["type"];
    if (type == "LineString") {
      ++lines;
      EXPECT_TRUE(f["properties"].contains("link_id"));
      EXPECT_TRUE(f["properties"].contains("tile"));
      if (f["properties"]["network"] == "rivers") {
        // width is a real field: "20" is a number, "x" is not a number: a string.
        const auto& wv = f["properties"]["width"];
        EXPECT_TRUE(wv.is_number() || wv == "x");
        EXPECT_EQ(f["properties"]["name"], "Spree");
      }
    } else {
      EXPECT_EQ(type, "Point");
      ++points;
      EXPECT_TRUE(f["properties"].contains("kind"));
    }
  }
  EXPECT_EQ(lines, 5u);
  EXPECT_EQ(points, 8u);
  // The road's end at the bridge deck takes the deck's z; coordinates round-trip.
  const auto& road0 = j["features"][8]["geometry"]["coordinates"];
  EXPECT_EQ(road0[1][2].get<double>(), 112.5);
  EXPECT_EQ(road0[0][0].get<double>(), x.networks[1].links[0].points[0].x);
  // GDAL reads it too.
  GDALAllRegister();
  Ds ds(static_cast<GDALDataset*>(GDALOpenEx(out.c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr)));
  ASSERT_TRUE(ds);
  EXPECT_EQ(ds->GetLayer(0)->GetFeatureCount(), 13);
}

TEST_F(ExtractWriters, ReprojectionMovesEveryPointOnceAndKeepsTheMeshWatertight) {
  auto t = test::network_tiles();
  for (auto& m : t) m.crs_wkt = utm33();
  ExtractOptions o;
  LevelExtract x = extract_level(tiles_from_models({&t[0], &t[1]}, {"0_0", "1_0"}), o);
  const LevelExtract before = x;
  const std::string wgs84 = resolve_crs("EPSG:4326", "test");
  reproject(x, wgs84);
  EXPECT_EQ(x.crs_wkt, wgs84);
  const Transform tr(utm33(), wgs84, "test");
  ASSERT_EQ(x.surface.vertices.size(), before.surface.vertices.size());
  for (std::size_t i = 0; i < x.surface.vertices.size(); ++i) {
    const Vec2 e = tr.apply(before.surface.vertices[i].xy(), "test");
    EXPECT_EQ(x.surface.vertices[i].x, e.x);
    EXPECT_EQ(x.surface.vertices[i].y, e.y);
    EXPECT_EQ(x.surface.vertices[i].z, before.surface.vertices[i].z);  // z unchanged
    EXPECT_GT(e.x, 10);  // lon / lat order: UTM 33N is around 15 E
    EXPECT_LT(e.x, 20);
  }
  EXPECT_EQ(x.surface.triangles, before.surface.triangles);
  const WatertightReport a = check_watertight(before.surface), b = check_watertight(x.surface);
  EXPECT_EQ(a.boundary_edges, b.boundary_edges);
  EXPECT_EQ(b.non_manifold_edges, 0u);
  // The cut link's border end and the next tile's start are still one point.
  EXPECT_EQ(x.networks[0].links[0].points.back(), x.networks[0].links[1].points.front());
  EXPECT_EQ(x.bridges[0].xy, tr.apply(before.bridges[0].xy, "test"));
  // The GeoPackage's layers are in the target CRS; the PLY reads back bit for bit.
  write_gpkg(x, dir_ / "w.gpkg");
  GDALAllRegister();
  Ds ds(static_cast<GDALDataset*>(
      GDALOpenEx((dir_ / "w.gpkg").c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr)));
  ASSERT_TRUE(ds);
  for (int i = 0; i < ds->GetLayerCount(); ++i) {
    ASSERT_TRUE(ds->GetLayer(i)->GetSpatialRef());
    EXPECT_STREQ(ds->GetLayer(i)->GetSpatialRef()->GetAuthorityCode(nullptr), "4326")
        << ds->GetLayer(i)->GetName();
  }
  write_ply(x.surface, dir_ / "w.ply");
  const test::Ply ply = test::read_ply(dir_ / "w.ply");
  EXPECT_EQ(ply.vertices, x.surface.vertices);
  EXPECT_EQ(ply.faces, x.surface.triangles);
}

TEST_F(ExtractWriters, ClippedPlyReadsBackTheSameVertices) {
  const auto t = utm_tiles();
  const Aoi aoi =
      Aoi::box({test::kGridX0 + 33.3, test::kGridY0 + 12.1, test::kGridX0 + 251.7, test::kGridY0 + 140.9});
  const LevelExtract x = extract_of(t, 1, &aoi);
  write_ply(x.surface, dir_ / "c.ply");
  const test::Ply ply = test::read_ply(dir_ / "c.ply");
  EXPECT_EQ(ply.vertices, x.surface.vertices);
  EXPECT_EQ(ply.faces, x.surface.triangles);
}

}  // namespace
}  // namespace tnm
