// export_glb / write_glb: the glb read back with tinygltf. Expected ECEF positions are
// computed here independently (OGR transform to WGS84, then GeographicLib).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/UTMUPS.hpp>
#include <cmath>
#include <map>
#include <memory>

#include "core/error.hpp"
#include "export/exporters.hpp"
#include "export/gltf_frame.hpp"
#include "export/merge_level.hpp"
#include "export/write_glb.hpp"
#include "export_test_util.hpp"
#include "glb_reader.hpp"
#include "grid_model.hpp"
#include "io/crs.hpp"
#include "two_tiles.hpp"

namespace tnm {
namespace {

using test::frame_point;
using test::load_glb;
using test::node_named;
using test::read_indices;
using test::read_vec3;
using ExportGlb = test::ExportDir;

// Working CRS point -> ECEF, without tnm's code: OGR to lon/lat, GeographicLib to ECEF.
class ReferenceEcef {
 public:
  explicit ReferenceEcef(const std::string& wkt) {
    src_.importFromWkt(wkt.c_str());
    dst_.importFromEPSG(4326);
    src_.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    dst_.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    ct_.reset(OGRCreateCoordinateTransformation(&src_, &dst_));
  }
  Vec3 operator()(const Vec3& p) const {
    double x = p.x, y = p.y;
    EXPECT_TRUE(ct_->Transform(1, &x, &y));
    Vec3 e;
    GeographicLib::Geocentric::WGS84().Forward(y, x, p.z, e.x, e.y, e.z);
    return e;
  }

 private:
  OGRSpatialReference src_, dst_;
  std::unique_ptr<OGRCoordinateTransformation> ct_;
};

double dist(const Vec3& a, const Vec3& b) { return std::hypot(a.x - b.x, a.y - b.y, a.z - b.z); }

std::array<TNModel, 2> utm_two_tiles() {
  std::array<TNModel, 2> t = {test::two_tile(0), test::two_tile(1)};
  for (auto& m : t) m.crs_wkt = test::utm13n_wkt();
  return t;
}

const tinygltf::Primitive& primitive_of(const tinygltf::Model& m, const std::string& node) {
  const tinygltf::Node* n = node_named(m, node);
  EXPECT_NE(n, nullptr) << node;
  return m.meshes.at(n->mesh).primitives.at(0);
}

// Accessor counts are the merged surface's vertex and triangle counts, min/max are
// present and tight, and translation + position is each merged vertex's ECEF.
TEST_F(ExportGlb, MergedTilesReadBackAsTheWeldedSurfaceInEcef) {
  const auto tiles = utm_two_tiles();
  const std::vector<const TNModel*> ptrs = {&tiles[0], &tiles[1]};
  for (std::size_t level : {0u, 1u}) {
    const LevelSurface merged = merge_level(ptrs, level);
    ExportOptions opt;
    opt.level = level;
    opt.ellipsoidal_heights = true;  // the reference takes the heights as they are
    const auto out = dir_ / ("l" + std::to_string(level) + ".glb");
    export_glb(ptrs, opt, out);
    const tinygltf::Model m = load_glb(out);
    EXPECT_EQ(m.asset.version, "2.0");
    const tinygltf::Primitive& p = primitive_of(m, "terrain");
    EXPECT_EQ(p.mode, TINYGLTF_MODE_TRIANGLES);
    const tinygltf::Accessor& pa = m.accessors.at(p.attributes.at("POSITION"));
    EXPECT_EQ(pa.count, merged.vertices.size());
    EXPECT_EQ(m.accessors.at(p.indices).count, 3 * merged.triangles.size());
    EXPECT_EQ(m.accessors.at(p.attributes.at("NORMAL")).count, merged.vertices.size());
    const auto pos = read_vec3(m, p.attributes.at("POSITION"));
    ASSERT_EQ(pa.minValues.size(), 3u);
    ASSERT_EQ(pa.maxValues.size(), 3u);
    for (int i = 0; i < 3; ++i) {
      double lo = INFINITY, hi = -INFINITY;
      for (const auto& q : pos) lo = std::min<double>(lo, q[i]), hi = std::max<double>(hi, q[i]);
      EXPECT_EQ(pa.minValues[i], lo);
      EXPECT_EQ(pa.maxValues[i], hi);
    }
    const auto idx = read_indices(m, p.indices);
    for (std::size_t t = 0; t < merged.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(idx[3 * t + k], merged.triangles[t][k]);
    const tinygltf::Node* root = node_named(m, "tnm");
    ASSERT_NE(root, nullptr);
    ASSERT_EQ(root->translation.size(), 3u);
    const ReferenceEcef ecef(tiles[0].crs_wkt);
    for (std::size_t i = 0; i < pos.size(); ++i)
      EXPECT_LT(dist(frame_point(root->translation, pos[i]), ecef(merged.vertices[i])), 1e-3) << i;
  }
}

// The centre (the root node's translation) is the ECEF of the centre of the surface's
// box, here a known point: UTM 13N (500000, 4790000) is on the zone's central
// meridian, 105 W, at the latitude GeographicLib's UTM inverse gives.
TEST_F(ExportGlb, CentreIsTheGeographicLibEcefOfAKnownPoint) {
  test::Grid g = test::fractal_grid(9, 9, 250.0, 3, 400.0);
  g.x0 = 500000 - 4 * 250.0;
  g.y0 = 4790000 - 4 * 250.0;
  for (double& z : g.z) z = 1000 + z - 200;  // any heights; the box centre is what counts
  double zlo = INFINITY, zhi = -INFINITY;
  for (double z : g.z) zlo = std::min(zlo, z), zhi = std::max(zhi, z);
  const TNModel model = test::grid_model(g, {1}, test::utm13n_wkt());
  ExportOptions ellipsoidal;
  ellipsoidal.ellipsoidal_heights = true;
  export_glb(model, ellipsoidal, dir_ / "c.glb");
  const tinygltf::Model m = load_glb(dir_ / "c.glb");
  double lat = 0, lon = 0;
  GeographicLib::UTMUPS::Reverse(13, true, 500000, 4790000, lat, lon);
  EXPECT_DOUBLE_EQ(lon, -105.0);
  Vec3 want;
  GeographicLib::Geocentric::WGS84().Forward(lat, lon, 0.5 * (zlo + zhi), want.x, want.y, want.z);
  const auto& t = node_named(m, "tnm")->translation;
  const Vec3 got = {t[0], -t[2], t[1]};  // glTF y-up back to ECEF z-up
  EXPECT_LT(dist(got, want), 1e-3) << got.x << " " << got.y << " " << got.z;

  // By default the heights are EGM96 orthometric: the same point, lifted onto the
  // ellipsoid by the geoid undulation there (about -15 m in Wyoming), along the normal.
  export_glb(model, {}, dir_ / "o.glb");
  const tinygltf::Model om = load_glb(dir_ / "o.glb");
  const auto& o = node_named(om, "tnm")->translation;
  const Vec3 ortho = {o[0], -o[2], o[1]};
  double glat = 0, glon = 0, h = 0;
  GeographicLib::Geocentric::WGS84().Reverse(ortho.x, ortho.y, ortho.z, glat, glon, h);
  EXPECT_NEAR(glat, lat, 1e-9);
  EXPECT_NEAR(glon, lon, 1e-9);
  const double undulation = h - 0.5 * (zlo + zhi);
  EXPECT_GT(undulation, -25.0);
  EXPECT_LT(undulation, -10.0);
}

// EGM96 puts the geoid 17.16 m above the WGS84 ellipsoid at longitude 0, latitude 0
// (the published value): an orthometric height of 100 m there is 117.16 m ellipsoidal.
TEST_F(ExportGlb, OrthometricHeightsGetTheEgm96Undulation) {
  const std::string wgs84 = resolve_crs("EPSG:4326", "test");
  std::vector<Vec3> p = {{0, 0, 100}};
  GltfFrame::ecef(wgs84, "test").to_geographic(p, "test");
  EXPECT_NEAR(p[0].z, 117.16, 0.05);
  std::vector<Vec3> q = {{0, 0, 100}};
  GltfFrame::ecef(wgs84, "test", GltfFrame::Heights::ellipsoidal).to_geographic(q, "test");
  EXPECT_EQ(q[0].z, 100.0);
}

// Each network is a LINES mesh named after it; every line point is bit-identical to a
// terrain position (the lines lie on the surface), and --networks selects them.
TEST_F(ExportGlb, NetworksAreLinesThroughTheSurfaceVertices) {
  auto tiles = test::network_tiles();
  for (auto& t : tiles) t.crs_wkt = test::utm13n_wkt();
  const std::vector<const TNModel*> ptrs = {&tiles[0], &tiles[1]};
  export_glb(ptrs, {}, dir_ / "n.glb");
  const tinygltf::Model m = load_glb(dir_ / "n.glb");
  const auto terrain = read_vec3(m, primitive_of(m, "terrain").attributes.at("POSITION"));
  const std::map<std::string, std::size_t> segments = {{"rivers", 4}, {"roads", 2}};
  for (const auto& [name, segs] : segments) {
    const tinygltf::Primitive& p = primitive_of(m, name);
    EXPECT_EQ(p.mode, TINYGLTF_MODE_LINE);
    EXPECT_EQ(m.meshes.at(node_named(m, name)->mesh).name, name);
    const auto idx = read_indices(m, p.indices);
    EXPECT_EQ(idx.size(), 2 * segs) << name;
    const auto pts = read_vec3(m, p.attributes.at("POSITION"));
    for (const auto& q : pts)
      EXPECT_NE(std::find(terrain.begin(), terrain.end(), q), terrain.end())
          << name << " point off the surface";
    const tinygltf::Material& mat = m.materials.at(p.material);
    EXPECT_TRUE(mat.extensions.count("KHR_materials_unlit"));
  }
  EXPECT_NE(std::find(m.extensionsUsed.begin(), m.extensionsUsed.end(), "KHR_materials_unlit"),
            m.extensionsUsed.end());

  ExportOptions rivers;
  rivers.networks = {"rivers"};
  export_glb(ptrs, rivers, dir_ / "r.glb");
  const tinygltf::Model r = load_glb(dir_ / "r.glb");
  EXPECT_NE(node_named(r, "rivers"), nullptr);
  EXPECT_EQ(node_named(r, "roads"), nullptr);
}

// --local: the working CRS, centred on the box centre, axes (x, z, -y).
TEST_F(ExportGlb, LocalFrameIsTheWorkingCrs) {
  const auto tiles = utm_two_tiles();
  const std::vector<const TNModel*> ptrs = {&tiles[0], &tiles[1]};
  ExportOptions opt;
  opt.level = 1;
  export_glb(ptrs, opt, dir_ / "local.glb", GltfFrame::Kind::local);
  const tinygltf::Model m = load_glb(dir_ / "local.glb");
  const LevelSurface merged = merge_level(ptrs, 1);
  Box2 box;
  double zlo = INFINITY, zhi = -INFINITY;
  for (const Vec3& v : merged.vertices)
    box.expand(v.x, v.y), zlo = std::min(zlo, v.z), zhi = std::max(zhi, v.z);
  const auto& t = node_named(m, "tnm")->translation;
  EXPECT_DOUBLE_EQ(t[0], 0.5 * (box.min_x + box.max_x));
  EXPECT_DOUBLE_EQ(t[1], 0.5 * (zlo + zhi));
  EXPECT_DOUBLE_EQ(t[2], -0.5 * (box.min_y + box.max_y));
  const auto pos = read_vec3(m, primitive_of(m, "terrain").attributes.at("POSITION"));
  for (std::size_t i = 0; i < pos.size(); ++i)
    EXPECT_LT(dist(frame_point(t, pos[i]), merged.vertices[i]), 1e-5);
}

// 90 601 vertices: 32-bit indices; normals unit length, pointing up (along the
// ellipsoid's outward direction) on a steep-ish seeded terrain, and the triangles
// counter-clockwise seen from above in glTF's frame too.
TEST_F(ExportGlb, LargeSurfaceUsesUint32IndicesAndUpwardUnitNormals) {
  test::Grid g = test::fractal_grid(301, 301, 30.0, 17, 300.0);
  g.x0 = 480000;
  g.y0 = 4500000;
  const TNModel model = test::grid_model(g, {1}, test::utm13n_wkt());
  export_glb(model, {}, dir_ / "big.glb");
  const tinygltf::Model m = load_glb(dir_ / "big.glb");
  const tinygltf::Primitive& p = primitive_of(m, "terrain");
  EXPECT_EQ(m.accessors.at(p.indices).componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
  const auto pos = read_vec3(m, p.attributes.at("POSITION"));
  const auto nrm = read_vec3(m, p.attributes.at("NORMAL"));
  ASSERT_EQ(pos.size(), 301u * 301u);
  const auto& t = node_named(m, "tnm")->translation;
  for (std::size_t i = 0; i < nrm.size(); ++i) {
    const auto& n = nrm[i];
    EXPECT_NEAR(std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), 1.0, 1e-5);
    const Vec3 q = frame_point(t, pos[i]);
    const double r = std::hypot(q.x, q.y, q.z);
    const double up = (n[0] * q.x - n[2] * q.y + n[1] * q.z) / r;  // normal (frame) . radial
    EXPECT_GT(up, 0.5) << i;
  }
  const auto idx = read_indices(m, p.indices);
  for (std::size_t k = 0; k < idx.size(); k += 3) {
    const Vec3 a = frame_point(t, pos[idx[k]]), b = frame_point(t, pos[idx[k + 1]]),
               c = frame_point(t, pos[idx[k + 2]]);
    const Vec3 u = {b.x - a.x, b.y - a.y, b.z - a.z}, v = {c.x - a.x, c.y - a.y, c.z - a.z};
    const Vec3 n = {u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x};
    ASSERT_GT(n.x * a.x + n.y * a.y + n.z * a.z, 0) << "triangle " << k / 3 << " faces down";
  }
}

TEST_F(ExportGlb, LocalEngineeringCrsNeedsLocalFrame) {
  const std::array<TNModel, 2> tiles = {test::two_tile(0), test::two_tile(1)};  // LOCAL_CS
  const std::vector<const TNModel*> ptrs = {&tiles[0], &tiles[1]};
  EXPECT_THAT(test::error_of<InputError>([&] { export_glb(ptrs, {}, dir_ / "x.glb"); }),
              ::testing::HasSubstr("--local"));
  EXPECT_TRUE(files().empty());
  export_glb(ptrs, {}, dir_ / "x.glb", GltfFrame::Kind::local);
  EXPECT_EQ(files(), std::vector<std::string>{"x.glb"});
}

TEST_F(ExportGlb, BadRequestsWriteNothingAndKeepThePreviousFile) {
  const auto tiles = utm_two_tiles();
  const std::vector<const TNModel*> ptrs = {&tiles[0], &tiles[1]};
  export_glb(ptrs, {}, dir_ / "a.glb");
  const auto before = std::filesystem::file_size(dir_ / "a.glb");
  ExportOptions bad;
  bad.level = 5;
  EXPECT_THAT(test::error_of<ConfigError>([&] { export_glb(ptrs, bad, dir_ / "a.glb"); }),
              ::testing::HasSubstr("level 5"));
  ExportOptions unknown;
  unknown.networks = {"canals"};
  EXPECT_THAT(test::error_of<ConfigError>([&] { export_glb(ptrs, unknown, dir_ / "a.glb"); }),
              ::testing::HasSubstr("canals"));
  EXPECT_EQ(files(), std::vector<std::string>{"a.glb"});
  EXPECT_EQ(std::filesystem::file_size(dir_ / "a.glb"), before);
  EXPECT_THROW(export_glb(std::vector<const TNModel*>{}, {}, dir_ / "b.glb"), ConfigError);
}

}  // namespace
}  // namespace tnm
