#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <ogr_core.h>
#include <gdal_priv.h>
#include <ogr_geometry.h>
#include <ogrsf_frmts.h>

#include <cmath>
#include <iostream>
#include <memory>

#include "core/error.hpp"
#include "core/timer.hpp"
#include "gdal_fixtures.hpp"
#include "io/crs.hpp"
#include "io/domain_clipper.hpp"
#include "io/readers.hpp"
#include "io/self_intersection.hpp"

namespace tnm {
namespace {

using test::TestField;
using testing::HasSubstr;

const std::string& utm13() {
  static const std::string w = resolve_crs("EPSG:32613", "crs");
  return w;
}

template <class F>
void expect_input_error(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    for (const auto& p : parts) EXPECT_THAT(e.what(), HasSubstr(p));
  }
}

const TerrainSamples& rockies_dem() {
  static const TerrainSamples s =
      read_terrain(test::terrain(test::shared("rockies_north_prism_dem.tif")), {}, utm13(), "skip");
  return s;
}

// Independent check: point inside the outline or within 1 mm of it.
bool inside_or_on(const std::vector<Vec2>& poly, Vec2 p) {
  bool in = false;
  for (std::size_t i = 0, n = poly.size(); i < n; ++i) {
    const Vec2 a = poly[i], b = poly[(i + 1) % n];
    if (distance2_point_segment(p, a, b) <= 1e-6) return true;
    if ((a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y)) in = !in;
  }
  return in;
}

VectorLayer read_rockies(const std::string& layer, NetworkClass cls, std::vector<std::string>* warnings) {
  const NetworkInput in = test::network(layer, test::shared("rockies_north_gshhg.gpkg"), layer, cls);
  Timer t;
  VectorLayer v = read_network(in, {}, utm13(), rockies_dem().domain, "fail", warnings);
  std::cout << "[ time ] rockies_north_gshhg.gpkg:" << layer << " -> EPSG:32613, clipped: " << t.seconds()
            << " s\n";
  return v;
}

void expect_inside_domain(const VectorLayer& v) {
  const auto& domain = rockies_dem().domain;
  for (const Feature& f : v.features)
    for (const FeaturePart& p : f.parts) {
      ASSERT_GE(p.points.size(), p.closed ? 3u : 2u);
      for (const Vec3& q : p.points) ASSERT_TRUE(inside_or_on(domain, q.xy())) << "fid " << f.fid;
      for (std::size_t i = 1; i < p.points.size(); ++i)
        ASSERT_FALSE(p.points[i].x == p.points[i - 1].x && p.points[i].y == p.points[i - 1].y);
    }
}

TEST(VectorReader, RockiesRiversClippedToTheDem) {
  std::vector<std::string> warnings;
  const VectorLayer v = read_rockies("rivers", NetworkClass::river, &warnings);
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(v.layer, "rivers");
  ASSERT_EQ(v.fields.size(), 2u);
  EXPECT_EQ(v.fields[0], (Field{"level", Field::Type::integer}));
  EXPECT_EQ(v.fields[1], (Field{"class", Field::Type::string}));
  // Of the 30 rivers, fid 15 (8 vertices) lies in the south-west corner strip between
  // the cell edges and the outer post centres: it is clipped away.
  EXPECT_EQ(v.features.size(), 29u);
  for (const Feature& f : v.features) EXPECT_NE(f.fid, 15);
  for (std::size_t i = 1; i < v.features.size(); ++i) EXPECT_LT(v.features[i - 1].fid, v.features[i].fid);
  std::size_t vertices = 0, clipped_ends = 0;
  const io_detail::DomainClipper clip(rockies_dem().domain);
  for (const Feature& f : v.features) {
    ASSERT_EQ(f.values.size(), 2u);
    EXPECT_FALSE(f.values[0].empty());
    for (const FeaturePart& p : f.parts) {
      if (p.closed) {
        EXPECT_FALSE(p.clipped_start || p.clipped_end);  // a small loop (4 vertices)
      }
      vertices += p.points.size();
      for (const Vec3& q : p.points) EXPECT_TRUE(std::isnan(q.z));  // z: sample
      if (p.clipped_start) {
        ++clipped_ends;
        EXPECT_TRUE(clip.on_outline(p.points.front().xy()));
      }
      if (p.clipped_end) {
        ++clipped_ends;
        EXPECT_TRUE(clip.on_outline(p.points.back().xy()));
      }
    }
  }
  // The lines end on the cell-edge border, outside the post centres: cut there.
  EXPECT_GT(clipped_ends, 10u);
  EXPECT_GT(vertices, 5500u);
  EXPECT_LT(vertices, 6247u + 100u);
  expect_inside_domain(v);
}

TEST(VectorReader, RockiesLakesAreClosedRings) {
  const VectorLayer v = read_rockies("lakes", NetworkClass::lake, nullptr);
  EXPECT_EQ(v.features.size(), 21u);
  ASSERT_EQ(v.fields.size(), 3u);
  EXPECT_EQ(v.fields[2].name, "clipped");
  for (const Feature& f : v.features) {
    ASSERT_FALSE(f.parts.empty());
    for (const FeaturePart& p : f.parts) {
      EXPECT_TRUE(p.closed) << f.fid;
      EXPECT_FALSE(p.points.front().x == p.points.back().x && p.points.front().y == p.points.back().y);
      EXPECT_FALSE(io_detail::find_self_intersection(p.points, true)) << f.fid;
    }
  }
  expect_inside_domain(v);
}

TEST(VectorReader, RockiesBorders) {
  const VectorLayer v = read_rockies("borders", NetworkClass::other, nullptr);
  EXPECT_GT(v.features.size(), 20u);
  EXPECT_LE(v.features.size(), 30u);
  expect_inside_domain(v);
}

TEST(VectorReader, WhereFilterAndLonLatWorkingCrs) {
  NetworkInput in =
      test::network("rivers", test::shared("rockies_north_gshhg.gpkg"), "rivers", NetworkClass::river);
  in.where = "level = 1";
  const TerrainSamples dem = read_terrain(test::terrain(test::shared("rockies_north_prism_dem.tif")), {},
                                          resolve_crs("EPSG:4326", "c"), "skip");
  const VectorLayer v = read_network(in, {}, resolve_crs("EPSG:4326", "c"), dem.domain, "fail", nullptr);
  EXPECT_EQ(v.features.size(), 4u);  // README: 4 permanent major rivers
  for (const Feature& f : v.features) EXPECT_EQ(f.values[0], "1");
  in.where = "level = = 1";
  try {
    read_network(in, {}, resolve_crs("EPSG:4326", "c"), dem.domain, "fail", nullptr);
    ADD_FAILURE() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("networks[rivers].where"));
  }
}

// ---- small synthetic layers (EPSG:32613, working CRS the same) ----

std::vector<Vec2> square(double lo, double hi) { return {{lo, lo}, {hi, lo}, {hi, hi}, {lo, hi}}; }

struct Synthetic {
  test::TempDir dir;
  std::string path = dir.file("net.gpkg");
  std::vector<std::string> warnings;

  VectorLayer read(const std::string& layer, NetworkClass cls, const std::string& on_bad = "fail",
                   ZSource z = ZSource::sample, const std::string& z_field = "") {
    NetworkInput in = test::network(layer, path, layer, cls);
    in.z = z;
    in.z_field = z_field;
    return read_network(in, {}, utm13(), square(0, 100), on_bad, &warnings);
  }
};

TEST(VectorReader, LinePiecesKeepDirectionOrderAndInterpolatedZ) {
  Synthetic s;
  // In, out across x = 100, back in, out across y = 0.
  test::write_layer(s.path, "roads", test::epsg_wkt(32613), wkbLineString25D, {{"name"}},
                    {{"LINESTRING Z (60 50 0, 150 50 90, 150 60 90, 50 60 190, 50 -50 300)", {"a"}}});
  const VectorLayer v = s.read("roads", NetworkClass::road, "fail", ZSource::geometry);
  ASSERT_EQ(v.features.size(), 1u);
  const auto& parts = v.features[0].parts;
  ASSERT_EQ(parts.size(), 2u);
  ASSERT_EQ(parts[0].points.size(), 2u);
  EXPECT_EQ(parts[0].points[0], (Vec3{60, 50, 0}));
  EXPECT_EQ(parts[0].points[1].x, 100);
  EXPECT_EQ(parts[0].points[1].y, 50);
  EXPECT_NEAR(parts[0].points[1].z, 40, 1e-12);
  EXPECT_FALSE(parts[0].clipped_start);
  EXPECT_TRUE(parts[0].clipped_end);
  ASSERT_EQ(parts[1].points.size(), 3u);
  EXPECT_EQ(parts[1].points[0], (Vec3{100, 60, 140}));
  EXPECT_EQ(parts[1].points[1], (Vec3{50, 60, 190}));
  EXPECT_EQ(parts[1].points[2].x, 50);
  EXPECT_NEAR(parts[1].points[2].y, 0, 1e-12);
  EXPECT_NEAR(parts[1].points[2].z, 250, 1e-12);
  EXPECT_TRUE(parts[1].clipped_start);
  EXPECT_TRUE(parts[1].clipped_end);
  EXPECT_EQ(v.features[0].values, (std::vector<std::string>{"a"}));
}

TEST(VectorReader, LakeCutByTheDomainStaysAClosedRing) {
  Synthetic s;
  test::write_layer(s.path, "lakes", test::epsg_wkt(32613), wkbPolygon, {{"hoh", TestField::Type::real}},
                    {{"POLYGON ((80 40, 120 40, 120 60, 80 60, 80 40))", {"12.25"}},
                     {"POLYGON ((10 10, 30 10, 30 30, 10 30, 10 10), (15 15, 15 20, 20 20, 15 15))", {"7.5"}},
                     {"POLYGON ((200 200, 210 200, 210 210, 200 200))", {"1"}}});
  const VectorLayer v = s.read("lakes", NetworkClass::lake, "fail", ZSource::attribute, "hoh");
  ASSERT_EQ(v.features.size(), 2u);  // the third lies outside
  EXPECT_EQ(v.fields[0].type, Field::Type::real);
  EXPECT_EQ(v.features[0].values[0], "12.25");
  const auto& cut = v.features[0].parts;
  ASSERT_EQ(cut.size(), 1u);
  EXPECT_TRUE(cut[0].closed);
  EXPECT_EQ(cut[0].points.size(), 4u);
  Box2 b;
  for (const Vec3& p : cut[0].points) {
    b.expand(p.x, p.y);
    EXPECT_EQ(p.z, 12.25);
  }
  EXPECT_EQ(b, (Box2{80, 40, 100, 60}));
  // Entirely inside: shell and hole unchanged, closing point dropped.
  const auto& inner = v.features[1].parts;
  ASSERT_EQ(inner.size(), 2u);
  EXPECT_EQ(inner[0].points.size(), 4u);
  EXPECT_EQ(inner[0].points[0], (Vec3{10, 10, 7.5}));
  EXPECT_EQ(inner[1].points.size(), 3u);
}

// A layer wholly off the terrain (a wrong CRS, typically) is an empty network, with a
// warning that says so; one partly on it is clipped quietly.
TEST(VectorReader, ALayerWhollyOffTheTerrainWarns) {
  Synthetic s;
  test::write_layer(s.path, "roads", test::epsg_wkt(32613), wkbLineString, {},
                    {{"LINESTRING (5000 5000, 5100 5050)", {}}, {"LINESTRING (7000 5000, 7100 5050)", {}}});
  const VectorLayer off = s.read("roads", NetworkClass::road);
  EXPECT_TRUE(off.features.empty());
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_THAT(s.warnings[0], HasSubstr("none of its 2 feature(s) reaches the terrain domain"));
  EXPECT_THAT(s.warnings[0], HasSubstr("networks[roads].crs"));
  Synthetic t;
  test::write_layer(t.path, "roads", test::epsg_wkt(32613), wkbLineString, {},
                    {{"LINESTRING (5000 5000, 5100 5050)", {}}, {"LINESTRING (10 10, 20 20)", {}}});
  EXPECT_EQ(t.read("roads", NetworkClass::road).features.size(), 1u);
  EXPECT_TRUE(t.warnings.empty());
}

TEST(VectorReader, ClosedLinesInALakeLayerAreRings) {
  Synthetic s;
  test::write_layer(s.path, "shores", test::epsg_wkt(32613), wkbLineString, {},
                    {{"LINESTRING (10 10, 20 10, 20 20, 10 10)", {}},
                     {"LINESTRING (90 50, 110 50, 110 60, 90 60, 90 50)", {}}});
  const VectorLayer v = s.read("shores", NetworkClass::lake);
  ASSERT_EQ(v.features.size(), 2u);
  EXPECT_TRUE(v.features[0].parts[0].closed);
  EXPECT_EQ(v.features[0].parts[0].points.size(), 3u);
  EXPECT_TRUE(v.features[1].parts[0].closed);  // clipped as an area
  EXPECT_EQ(v.features[1].parts[0].points.size(), 4u);
}

TEST(VectorReader, ClosedRoadLoopInsideStaysClosed) {
  Synthetic s;
  test::write_layer(s.path, "loops", test::epsg_wkt(32613), wkbLineString, {},
                    {{"LINESTRING (10 10, 20 10, 20 20, 10 20, 10 10)", {}},
                     {"LINESTRING (90 50, 110 50, 110 60, 90 60, 90 50)", {}}});
  const VectorLayer v = s.read("loops", NetworkClass::road);
  ASSERT_EQ(v.features.size(), 2u);
  EXPECT_TRUE(v.features[0].parts[0].closed);
  EXPECT_EQ(v.features[0].parts[0].points.size(), 4u);
  // Cut by x = 100: one open piece from the outline round through the start and back.
  ASSERT_EQ(v.features[1].parts.size(), 1u);
  const FeaturePart& p = v.features[1].parts[0];
  EXPECT_FALSE(p.closed);
  EXPECT_EQ(p.points.front().x, 100);
  EXPECT_EQ(p.points.front().y, 60);
  EXPECT_EQ(p.points.back().x, 100);
  EXPECT_EQ(p.points.back().y, 50);
  EXPECT_EQ(p.points.size(), 4u);  // (100,60) (90,60) (90,50) (100,50)
}

TEST(VectorReader, MissingFileAndLayer) {
  Synthetic s;
  expect_input_error([&] { s.read("rivers", NetworkClass::river); }, {"net.gpkg: file not found"});
  test::write_layer(s.path, "a", test::epsg_wkt(32613), wkbLineString, {}, {});
  test::write_layer(s.path, "b", test::epsg_wkt(32613), wkbLineString, {}, {});
  expect_input_error([&] { s.read("rivers", NetworkClass::river); },
                     {"net.gpkg: layer 'rivers' not found (layers: a, b)"});
}

TEST(VectorReader, LayerWithoutCrsNeedsCrsSet) {
  Synthetic s;
  test::write_layer(s.path, "roads", "", wkbLineString, {}, {{"LINESTRING (10 10, 20 20)", {}}});
  expect_input_error([&] { s.read("roads", NetworkClass::road); },
                     {"net.gpkg:roads: layer has no CRS (set networks[roads].crs)"});
  NetworkInput in = test::network("roads", s.path, "roads", NetworkClass::road);
  in.crs = "EPSG:32613";
  EXPECT_EQ(read_network(in, {}, utm13(), square(0, 100), "fail", nullptr).features.size(), 1u);
}

TEST(VectorReader, UnclosedLake) {
  Synthetic s;
  test::write_layer(s.path, "lakes", test::epsg_wkt(32613), wkbLineString, {},
                    {{"LINESTRING (10 10, 20 10, 20 20, 10 20)", {}}});
  expect_input_error([&] { s.read("lakes", NetworkClass::lake); }, {"net.gpkg:lakes fid 1", "unclosed lake"});
}

TEST(VectorReader, ZeroLengthLink) {
  Synthetic s;
  test::write_layer(s.path, "roads", test::epsg_wkt(32613), wkbLineString, {},
                    {{"LINESTRING (10 10, 20 20)", {}}, {"LINESTRING (30 30, 30 30, 30 30)", {}}});
  expect_input_error([&] { s.read("roads", NetworkClass::road); },
                     {"net.gpkg:roads fid 2: zero-length link"});
}

TEST(VectorReader, SelfIntersectingLink) {
  Synthetic s;
  test::write_layer(s.path, "roads", test::epsg_wkt(32613), wkbLineString, {},
                    {{"LINESTRING (10 10, 30 30, 30 10, 10 30)", {}}});
  expect_input_error([&] { s.read("roads", NetworkClass::road); },
                     {"net.gpkg:roads fid 1: self-intersecting link at (20, 20)"});
}

TEST(VectorReader, ZGeometryOn2DData) {
  Synthetic s;
  test::write_layer(s.path, "roads", test::epsg_wkt(32613), wkbLineString, {},
                    {{"LINESTRING (10 10, 20 20)", {}}});
  expect_input_error([&] { s.read("roads", NetworkClass::road, "skip", ZSource::geometry); },
                     {"roads fid 1: z: geometry but the geometry has no Z"});
}

TEST(VectorReader, ZAttributeMissingFieldOrNull) {
  Synthetic s;
  test::write_layer(
      s.path, "lakes", test::epsg_wkt(32613), wkbPolygon, {{"hoh", TestField::Type::real}},
      {{"POLYGON ((10 10, 20 10, 20 20, 10 10))", {"5"}}, {"POLYGON ((30 30, 40 30, 40 40, 30 30))", {""}}});
  expect_input_error([&] { s.read("lakes", NetworkClass::lake, "fail", ZSource::attribute, "level"); },
                     {"z_field 'level' not found", "hoh"});
  expect_input_error([&] { s.read("lakes", NetworkClass::lake, "skip", ZSource::attribute, "hoh"); },
                     {"lakes fid 2", "z_field 'hoh' is null"});
}

TEST(VectorReader, GeometryTypeMustFitTheClass) {
  Synthetic s;
  test::write_layer(s.path, "wells", test::epsg_wkt(32613), wkbPoint, {}, {{"POINT (10 10)", {}}});
  expect_input_error([&] { s.read("wells", NetworkClass::river); },
                     {"wells fid 1: geometry type Point does not fit class river"});
}

TEST(VectorReader, SkipTurnsBadLinksIntoWarnings) {
  Synthetic s;
  test::write_layer(s.path, "lakes", test::epsg_wkt(32613), wkbLineString, {},
                    {{"LINESTRING (10 10, 20 10, 20 20, 10 20)", {}},
                     {"LINESTRING (50 50, 60 50, 60 60, 50 50)", {}},
                     {"LINESTRING (30 30, 30 30, 30 30, 30 30)", {}},
                     {"LINESTRING (70 70, 90 90, 90 70, 70 90, 70 70)", {}}});
  const VectorLayer v = s.read("lakes", NetworkClass::lake, "skip");
  ASSERT_EQ(v.features.size(), 1u);
  EXPECT_EQ(v.features[0].fid, 2);
  ASSERT_EQ(s.warnings.size(), 3u);
  EXPECT_THAT(s.warnings[0], HasSubstr("fid 1: unclosed lake"));
  EXPECT_THAT(s.warnings[1], HasSubstr("fid 3: zero-length link"));
  EXPECT_THAT(s.warnings[2], HasSubstr("fid 4: self-intersecting link at (80, 80)"));
  for (const auto& w : s.warnings) EXPECT_THAT(w, HasSubstr("skipped"));
}

TEST(VectorReader, MultiPartsAndFidOrder) {
  Synthetic s;
  test::write_layer(s.path, "rivers", test::epsg_wkt(32613), wkbMultiLineString,
                    {{"w", TestField::Type::real}},
                    {{"MULTILINESTRING ((1 1, 2 2, 2 2, 3 1), (5 5, 6 6))", {"0.1"}}, {"", {"2"}}});
  // A feature without geometry is a bad feature: fatal with fail, listed with skip.
  EXPECT_THROW(s.read("rivers", NetworkClass::river), InputError);
  const VectorLayer v = s.read("rivers", NetworkClass::river, "skip");
  ASSERT_EQ(v.features.size(), 1u);  // the second has no geometry
  ASSERT_EQ(v.features[0].parts.size(), 2u);
  EXPECT_EQ(v.features[0].parts[0].points.size(), 3u);  // repeated point removed
  EXPECT_EQ(v.features[0].values[0], "0.1");
  ASSERT_EQ(v.skipped.size(), 1u);
  EXPECT_EQ(v.skipped[0].fid, 2);
  EXPECT_THAT(v.skipped[0].reason, HasSubstr("no geometry"));
  EXPECT_TRUE(std::isnan(v.skipped[0].x));
}

// Skipped features are listed with their fid, reason and position (working CRS).
TEST(VectorReader, SkippedFeaturesAreListedWithTheirPosition) {
  Synthetic s;
  test::write_layer(s.path, "lakes", test::epsg_wkt(32613), wkbLineString, {},
                    {{"LINESTRING (10 10, 20 10, 20 20)", {}},
                     {"LINESTRING (50 50, 60 50, 60 60, 50 50)", {}},
                     {"LINESTRING (70 70, 90 90, 90 70, 70 90, 70 70)", {}}});
  const VectorLayer v = s.read("lakes", NetworkClass::lake, "skip");
  ASSERT_EQ(v.skipped.size(), 2u);
  EXPECT_EQ(v.skipped[0].fid, 1);
  EXPECT_THAT(v.skipped[0].reason, HasSubstr("unclosed lake"));
  EXPECT_NEAR(v.skipped[0].x, 20, 1e-9);  // where the line ends
  EXPECT_NEAR(v.skipped[0].y, 20, 1e-9);
  EXPECT_EQ(v.skipped[1].fid, 3);
  EXPECT_THAT(v.skipped[1].reason, HasSubstr("self-intersecting"));
  EXPECT_NEAR(v.skipped[1].x, 80, 1e-9);
  EXPECT_NEAR(v.skipped[1].y, 80, 1e-9);
}

// Heights taken from the data must be finite: NaN Z with z: geometry is a bad feature.
TEST(VectorReader, NonFiniteGeometryZIsABadFeature) {
  Synthetic s;
  test::write_layer(s.path, "roads", test::epsg_wkt(32613), wkbLineString25D, {},
                    {{"LINESTRING Z (10 10 5, 20 10 6)", {}}, {"LINESTRING Z (30 30 1, 40 30 7)", {}}});
  {  // WKT has no NaN: set it through the API (GeoPackage keeps it in the blob)
    GDALDatasetUniquePtr ds(GDALDataset::Open(s.path.c_str(), GDAL_OF_VECTOR | GDAL_OF_UPDATE));
    OGRLayer* l = ds->GetLayer(0);
    std::unique_ptr<OGRFeature> f(l->GetFeature(2));
    f->GetGeometryRef()->toLineString()->setPoint(0, 30, 30, std::nan(""));
    ASSERT_EQ(l->SetFeature(f.get()), OGRERR_NONE);
  }
  const VectorLayer ok = s.read("roads", NetworkClass::road, "skip", ZSource::geometry);
  ASSERT_EQ(ok.features.size(), 1u);
  ASSERT_EQ(ok.skipped.size(), 1u);
  EXPECT_EQ(ok.skipped[0].fid, 2);
  EXPECT_THAT(ok.skipped[0].reason, HasSubstr("non-finite height"));
  EXPECT_THROW(s.read("roads", NetworkClass::road, "fail", ZSource::geometry), InputError);
}

}  // namespace
}  // namespace tnm
