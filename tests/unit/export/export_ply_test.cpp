#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "export/exporters.hpp"
#include "export/level_surface.hpp"
#include "export_test_util.hpp"
#include "unit/store/tiny_model.hpp"

namespace tnm {
namespace {

using ::testing::HasSubstr;

// A small PLY reader for exactly what write_ply promises; fails the test on anything else.
struct Ply {
  std::vector<std::string> header;
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> faces;
};

template <class U>
U get_le(const std::string& b, std::size_t& at) {
  U v = 0;
  for (std::size_t i = 0; i < sizeof(U); ++i)
    v |= static_cast<U>(static_cast<unsigned char>(b[at + i])) << (8 * i);
  at += sizeof(U);
  return v;
}

Ply read_ply(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string b = ss.str();
  Ply ply;
  std::size_t at = 0;
  std::size_t nv = 0, nf = 0;
  for (;;) {
    const std::size_t eol = b.find('\n', at);
    if (eol == std::string::npos) {
      ADD_FAILURE() << "no end_header";
      return ply;
    }
    const std::string line = b.substr(at, eol - at);
    at = eol + 1;
    ply.header.push_back(line);
    if (line.rfind("element vertex ", 0) == 0) nv = std::stoul(line.substr(15));
    if (line.rfind("element face ", 0) == 0) nf = std::stoul(line.substr(13));
    if (line == "end_header") break;
  }
  EXPECT_EQ(b.size(), at + 24 * nv + 13 * nf) << "body size";
  if (b.size() != at + 24 * nv + 13 * nf) return ply;
  for (std::size_t i = 0; i < nv; ++i) {
    Vec3 v;
    v.x = std::bit_cast<double>(get_le<std::uint64_t>(b, at));
    v.y = std::bit_cast<double>(get_le<std::uint64_t>(b, at));
    v.z = std::bit_cast<double>(get_le<std::uint64_t>(b, at));
    ply.vertices.push_back(v);
  }
  for (std::size_t i = 0; i < nf; ++i) {
    EXPECT_EQ(static_cast<unsigned char>(b[at]), 3u) << "face " << i;
    ++at;
    std::array<std::uint32_t, 3> f;
    for (auto& x : f) x = get_le<std::uint32_t>(b, at);
    ply.faces.push_back(f);
  }
  return ply;
}

class ExportPly : public test::ExportDir {};

TEST_F(ExportPly, ReadsBackTheLevelsVerticesAndFaces) {
  const TNModel m = test::tiny_model();
  for (std::size_t k = 0; k < 2; ++k) {
    const auto out = dir_ / ("level" + std::to_string(k) + ".ply");
    ExportOptions opt;
    opt.level = k;
    export_ply(m, opt, out);
    const Ply ply = read_ply(out);
    EXPECT_THAT(ply.header,
                ::testing::ElementsAre(
                    "ply", "format binary_little_endian 1.0", "comment tnm level " + std::to_string(k),
                    "element vertex " + std::to_string(k ? 20 : 16), "property double x", "property double y",
                    "property double z", "element face " + std::to_string(k ? 24 : 18),
                    "property list uchar uint vertex_indices", "end_header"));
    const LevelSurface s = level_surface(m, k);
    EXPECT_EQ(ply.vertices, s.vertices);
    EXPECT_EQ(ply.faces, s.triangles);
    // The coarse level's vertices are the first 16 points, bit for bit.
    for (std::size_t i = 0; i < ply.vertices.size(); ++i) EXPECT_EQ(ply.vertices[i], m.points[i]);
  }
  EXPECT_THAT(files(), ::testing::ElementsAre("level0.ply", "level1.ply"));
}

TEST_F(ExportPly, OverwritesAndFailsCleanly) {
  const TNModel m = test::tiny_model();
  const auto out = dir_ / "t.ply";
  export_ply(m, {}, out);
  export_ply(m, {1, {}}, out);
  EXPECT_EQ(read_ply(out).faces.size(), 24u);
  // Parent is a regular file: RuntimeError naming the output, nothing left behind.
  const auto bad = out / "x.ply";
  EXPECT_THAT(test::error_of<RuntimeError>([&] { export_ply(m, {}, bad); }),
              HasSubstr(bad.string() + ": cannot write (create " + bad.string() + ".tmp."));
  EXPECT_THAT(files(), ::testing::ElementsAre("t.ply"));
  EXPECT_THAT(test::error_of<ConfigError>([&] {
                export_ply(m, {0, {"canals"}}, dir_ / "c.ply");
              }),
              HasSubstr("unknown network 'canals' (available: rivers, lakes, roads)"));
  EXPECT_THAT(test::error_of<ConfigError>([&] {
                export_ply(m, {5, {}}, dir_ / "c.ply");
              }),
              HasSubstr("level 5 does not exist"));
  EXPECT_THAT(files(), ::testing::ElementsAre("t.ply"));
}

}  // namespace
}  // namespace tnm
