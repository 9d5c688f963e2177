#include "store/tile_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <limits>

#include "core/checksum.hpp"
#include "core/error.hpp"
#include "support/synthetic.hpp"
#include "unit/store/framing_util.hpp"
#include "unit/store/tiny_model.hpp"

namespace tnm {
namespace {

using ::testing::HasSubstr;

// Compares every part of two models; doubles of the points bit by bit.
void expect_same_model(const TNModel& a, const TNModel& b) {
  EXPECT_EQ(a.crs_wkt, b.crs_wkt);
  ASSERT_EQ(a.points.size(), b.points.size());
  if (a.points.size()) {
    EXPECT_EQ(std::memcmp(a.points.points().data(), b.points.points().data(), a.points.size() * sizeof(Vec3)),
              0);
  }
  EXPECT_TRUE(
      std::equal(a.points.all_flags().begin(), a.points.all_flags().end(), b.points.all_flags().begin()));
  EXPECT_EQ(a.points.level_sizes(), b.points.level_sizes());
  EXPECT_EQ(a.networks, b.networks);
  EXPECT_EQ(a.levels, b.levels);
  EXPECT_EQ(a.bridges, b.bridges);
  EXPECT_EQ(a.report, b.report);
}

using test::get_u32;
using test::get_u64;
using test::put_u32;
using test::put_u64;
using test::reseal;
using test::sections_of;

// What a reader says of a file one format version ahead of it.
std::string version_refused() {
  return "format version " + std::to_string(kTileFormatVersion + 1) + ", this tnm reads " +
         std::to_string(kTileFormatVersion);
}

std::string decode_error(const std::string& bytes) {
  try {
    decode_tile(bytes, "tiles/3_4.tnt");
  } catch (const RuntimeError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(TileFile, TinyModelIsValid) {
  const TNModel m = test::tiny_model();
  for (std::size_t k = 0; k < m.levels.size(); ++k) {
    EXPECT_THAT(check_mesh(m.levels[k].mesh, m.points), ::testing::IsEmpty()) << "level " << k;
    EXPECT_THAT(check_links(m, k), ::testing::IsEmpty()) << "level " << k;
  }
  EXPECT_EQ(m.levels[0].mesh.num_triangles(), 18u);
  EXPECT_EQ(m.levels[1].mesh.num_triangles(), 24u);
  // Level 0 uses exactly the prefix [0, 16) of the points.
  EXPECT_EQ(m.levels[0].mesh.vertex_bound(), 16u);
}

TEST(TileFile, RoundTripIsLossless) {
  const TNModel m = test::tiny_model();
  const std::string bytes = encode_tile(m);
  expect_same_model(decode_tile(bytes, "tiny"), m);
}

TEST(TileFile, EmptyModelRoundTrips) {
  const TNModel m;
  expect_same_model(decode_tile(encode_tile(m), "empty"), m);
}

TEST(TileFile, EncodingAModelItFreesGivesTheSameBytes) {
  const TNModel m = test::tiny_model();
  TNModel taken = m;
  EXPECT_EQ(encode_tile(std::move(taken)), encode_tile(m));
  EXPECT_EQ(taken.points.size(), 0u);  // NOLINT(bugprone-use-after-move): left empty on purpose
  EXPECT_TRUE(taken.levels.empty());
}

TEST(TileFile, EncodingIsDeterministic) {
  const TNModel m = test::tiny_model();
  const std::string a = encode_tile(m);
  const TNModel copy = m;
  EXPECT_EQ(encode_tile(copy), a);
  EXPECT_EQ(encode_tile(decode_tile(a, "tiny")), a);
}

TEST(TileFile, LayoutMatchesTheReadme) {
  const std::string b = encode_tile(test::tiny_model());
  EXPECT_EQ(b.substr(0, 8), std::string("TNMTILE\0", 8));
  EXPECT_EQ(get_u32(b, 8), kTileFormatVersion);
  const auto secs = sections_of(b);
  std::vector<std::string> tags;
  for (const auto& s : secs) tags.push_back(s.tag);
  EXPECT_THAT(tags, ::testing::ElementsAre("HEAD", "NETW", "BRDG", "REPT", "PNTS", "LEVL", "PNTS", "LEVL"));
  for (const auto& s : secs)
    EXPECT_EQ(get_u32(b, s.payload + s.length), crc32(b.data() + s.payload, s.length));
  const std::size_t trailer = secs.back().payload + secs.back().length + 4;
  ASSERT_EQ(trailer + 12, b.size());
  EXPECT_EQ(b.substr(trailer, 8), std::string("TNMEND\0\0", 8));
  EXPECT_EQ(get_u32(b, trailer + 8), crc32(b.data(), trailer));
  // Each PNTS starts with the coordinate count (3 per point) of the points its level
  // adds: 16 at level 0, 4 more at level 1.
  EXPECT_EQ(get_u64(b, secs[4].payload), 3u * 16u);
  EXPECT_EQ(get_u64(b, secs[6].payload), 3u * 4u);
  // Each LEVL starts with its level's tolerance.
  EXPECT_EQ(get_u64(b, secs[5].payload), std::bit_cast<std::uint64_t>(0.5));
  // HEAD: crs, 4 counts, nodes, links, snapped, then 7 figures per level.
  const std::size_t crs = get_u64(b, secs[0].payload);
  std::size_t at = secs[0].payload + 8 + crs;
  EXPECT_EQ(get_u64(b, at), 20u);      // points
  EXPECT_EQ(get_u64(b, at + 16), 2u);  // levels
  EXPECT_EQ(secs[0].length, 8 + crs + 7 * 8 + 2 * 7 * 8);
  at += 7 * 8;
  double tol = 0;
  const std::uint64_t bits = get_u64(b, at);
  std::memcpy(&tol, &bits, 8);
  EXPECT_EQ(tol, 0.5);                  // level 0 tolerance
  EXPECT_EQ(get_u64(b, at + 32), 16u);  // level 0 vertices
  EXPECT_EQ(get_u64(b, at + 40), 18u);  // level 0 triangles
}

TEST(TileFile, HeadSummaryIsTheTilesFiguresAndIsReadAlone) {
  const TNModel m = test::tiny_model();
  const TileSummary t = summarize_tile(m);
  EXPECT_EQ(t.points, 20u);
  EXPECT_EQ(t.networks, 3u);
  EXPECT_EQ(t.bridges, 1u);
  ASSERT_EQ(t.levels.size(), 2u);
  EXPECT_EQ(t.levels[0].triangles, 18u);
  EXPECT_EQ(t.levels[1].vertices, 20u);
  EXPECT_EQ(t.levels[0].max_error, 0.4375);
  EXPECT_EQ(t.levels[0].rmse, 0.1875);
  std::uint64_t link_vertices = 0;
  for (const LinkChains& c : m.levels[1].chains) link_vertices += c.vertices.size();
  EXPECT_EQ(t.levels[1].link_vertices, link_vertices);

  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("tnm_tile_summary_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string good = encode_tile(m);
  const auto summary_error = [&](const std::string& bytes) -> std::string {
    write_file_atomic(dir / "t.tnt", bytes);
    try {
      read_tile_summary(dir / "t.tnt");
    } catch (const RuntimeError& e) {
      return e.what();
    }
    return "(no error)";
  };
  write_file_atomic(dir / "t.tnt", good);
  std::uint64_t size = 0;
  const TileSummary r = read_tile_summary(dir / "t.tnt", &size);
  EXPECT_EQ(size, good.size());
  EXPECT_EQ(std::memcmp(&r.points, &t.points, 6 * sizeof(std::uint64_t)), 0);
  ASSERT_EQ(r.levels.size(), t.levels.size());
  for (std::size_t k = 0; k < r.levels.size(); ++k)
    EXPECT_EQ(std::memcmp(&r.levels[k], &t.levels[k], sizeof(TileLevelSummary)), 0) << k;

  // Only HEAD is read: a damaged LEVL is decode_tile's to find.
  const auto secs = sections_of(good);
  std::string b = good;
  b[secs[3].payload] = static_cast<char>(b[secs[3].payload] ^ 1);
  EXPECT_EQ(summary_error(b), "(no error)");
  b = good;
  b[secs[0].payload + 9] = static_cast<char>(b[secs[0].payload + 9] ^ 1);
  EXPECT_THAT(summary_error(b), HasSubstr("t.tnt: section HEAD checksum mismatch"));
  EXPECT_THAT(summary_error(good.substr(0, 20)), HasSubstr("t.tnt: truncated at byte 20"));
  EXPECT_THAT(summary_error(good.substr(0, secs[0].payload + 5)), HasSubstr("truncated at byte"));
  EXPECT_THAT(summary_error("PK\3\4 a zip file"), HasSubstr("t.tnt: not a tnm tile file (bad magic)"));
  b = good;
  put_u32(b, 8, kTileFormatVersion + 1);
  EXPECT_THAT(summary_error(b), HasSubstr(version_refused()));
  EXPECT_THROW(read_tile_summary(dir / "missing.tnt"), RuntimeError);
  std::filesystem::remove_all(dir);
}

TEST(TileFile, HeadSummaryThatDisagreesWithTheSectionsIsRefused) {
  const std::string good = encode_tile(test::tiny_model());
  const auto secs = sections_of(good);
  const std::size_t levels_at = secs[0].payload + 8 + get_u64(good, secs[0].payload) + 7 * 8;
  std::string b = good;
  put_u64(b, levels_at + 40, 17);  // level 0 triangles
  reseal(b);
  EXPECT_THAT(decode_error(b),
              HasSubstr("tiles/3_4.tnt: section HEAD declares 17 level 0 triangles, section LEVL holds 18"));
  b = good;
  put_u64(b, levels_at + 24, 0);  // level 0 rmse: +0.0 instead of 0.1875
  reseal(b);
  EXPECT_THAT(decode_error(b),
              HasSubstr("section HEAD's level 0 tolerances or errors differ from section LEVL's"));
  b = good;
  put_u64(b, levels_at - 40, 1ull << 62);  // the level count, with valid checksums
  reseal(b);
  EXPECT_THAT(decode_error(b), HasSubstr("section HEAD: declares 4611686018427387904 levels"));
  b = good;
  put_u64(b, levels_at - 8, 5);  // samples snapped
  reseal(b);
  EXPECT_THAT(decode_error(b), HasSubstr("section HEAD declares 5 snapped samples, section REPT holds 0"));
}

// Random models with awkward values: -0.0, denormals, infinities, NaN in coordinates,
// empty and binary strings, kNone references, empty networks and levels.
TNModel random_model(std::uint64_t seed) {
  test::Rng rng(seed);
  const auto pick = [&](std::size_t n) { return static_cast<std::size_t>(rng.next() % n); };
  const double specials[] = {-0.0,
                             0.0,
                             std::numeric_limits<double>::denorm_min(),
                             -1e308,
                             std::numeric_limits<double>::infinity(),
                             0.1,
                             std::nextafter(1.0, 2.0)};
  const auto value = [&] { return pick(4) == 0 ? specials[pick(7)] : rng.uniform(-1e6, 1e6); };
  const auto text = [&] {
    std::string s(pick(12), '\0');
    for (auto& ch : s) ch = static_cast<char>(rng.next() & 0xFF);
    return s;
  };
  TNModel m;
  m.crs_wkt = text();
  // Every point belongs to a level (the finest holds them all), so no level, no point.
  const std::size_t nk = pick(4);
  const std::size_t np = nk ? pick(300) : 0;
  for (std::size_t i = 0; i < np; ++i) {
    Vec3 p{value(), value(), value()};
    if (pick(50) == 0) p.z = std::numeric_limits<double>::quiet_NaN();
    m.points.add(p, static_cast<std::uint8_t>(rng.next()));
  }
  std::vector<std::uint32_t> ls;
  for (std::size_t k = 0; k < nk; ++k)
    ls.push_back(k + 1 == nk ? static_cast<std::uint32_t>(np) : static_cast<std::uint32_t>(pick(np + 1)));
  std::sort(ls.begin(), ls.end());
  m.points.set_level_sizes(ls);
  // A node's (and a bridge's) vertex is in every level: among the coarsest's points.
  const auto vertex = [&] { return nk && ls[0] ? static_cast<VertexId>(pick(ls[0])) : kNone; };
  for (std::size_t n = 0, nn = pick(4); n < nn; ++n) {
    CurveNetwork net{text(), static_cast<NetworkClass>(pick(6)), {}, {}, {}};
    for (std::size_t f = 0, nf = pick(4); f < nf; ++f)
      net.fields.push_back({text(), static_cast<Field::Type>(pick(3))});
    for (std::size_t i = 0, ni = pick(6); i < ni; ++i)
      net.nodes.push_back({static_cast<NodeId>(i), pick(5) ? vertex() : kNone, static_cast<NodeKind>(pick(5)),
                           pick(2) == 0, value()});
    for (std::size_t i = 0, nl = pick(6); i < nl; ++i) {
      Link l{static_cast<LinkId>(i),
             kNone,
             kNone,
             static_cast<std::int64_t>(rng.next()),
             static_cast<std::uint32_t>(rng.next()),
             {}};
      if (!net.nodes.empty()) {
        l.from = static_cast<NodeId>(pick(net.nodes.size()));
        l.to = static_cast<NodeId>(pick(net.nodes.size()));
      }
      for (std::size_t f = 0; f < net.fields.size(); ++f) l.values.push_back(text());
      net.links.push_back(l);
    }
    m.networks.push_back(net);
  }
  for (std::size_t k = 0; k < nk; ++k) {
    // The level's points are the first ls[k] (none: no triangle, no chain vertex).
    const auto in_level = [&] { return static_cast<VertexId>(pick(ls[k])); };
    Level lv;
    lv.tolerance = value();
    lv.horizontal = value();
    lv.max_error = value();
    lv.rmse = value();
    const std::size_t nt = ls[k] ? pick(50) : 0;
    for (std::size_t t = 0; t < nt; ++t) lv.mesh.add_triangle(in_level(), in_level(), in_level());
    // Twins: a random pairing of the half-edges (any two may pair), the rest boundary;
    // flags in runs of random lengths.
    std::vector<HalfEdgeId> order(lv.mesh.num_half_edges());
    for (HalfEdgeId h = 0; h < order.size(); ++h) order[h] = h;
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[pick(i)]);
    for (std::size_t i = 0; i + 1 < order.size(); i += 2)
      if (pick(3)) {
        lv.mesh.set_twin(order[i], order[i + 1]);
        lv.mesh.set_twin(order[i + 1], order[i]);
      }
    for (HalfEdgeId h = 0; h < lv.mesh.num_half_edges(); ++h)
      lv.mesh.set_flags(
          h, pick(3) == 0 || h == 0 ? static_cast<std::uint8_t>(rng.next()) : lv.mesh.flags(h - 1));
    for (const auto& net : m.networks) {
      LinkChains c;
      for (std::size_t l = 0; l < net.links.size(); ++l) {
        std::vector<VertexId> chain(ls[k] ? pick(5) : 0);
        for (auto& v : chain) v = in_level();
        c.add_chain(chain);
      }
      lv.chains.push_back(c);
    }
    m.levels.push_back(lv);
  }
  if (!m.networks.empty())
    for (std::size_t i = 0, nb = pick(4); i < nb; ++i) {
      const auto un = static_cast<std::uint32_t>(pick(m.networks.size()));
      const auto ln = static_cast<std::uint32_t>(pick(m.networks.size()));
      const auto node = [&](std::uint32_t n) {
        return m.networks[n].nodes.empty() ? kNone : static_cast<NodeId>(pick(m.networks[n].nodes.size()));
      };
      m.bridges.push_back({un, node(un), ln, node(ln), vertex(), value(), value()});
    }
  m.report = {rng.next(), rng.next(), rng.next(), rng.next(), rng.next(), rng.next(),
              rng.next(), rng.next(), value(),    rng.next(), rng.next(), {}};
  for (std::size_t i = 0, nw = pick(4); i < nw; ++i) m.report.warnings.push_back(text());
  return m;
}

TEST(TileFile, RandomModelsRoundTripBitExactly) {
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const TNModel m = random_model(seed);
    const std::string bytes = encode_tile(m);
    const TNModel back = decode_tile(bytes, "random");
    expect_same_model(back, m);
    EXPECT_EQ(encode_tile(back), bytes);
    if (::testing::Test::HasFailure()) break;
  }
}

// An export of one level reads the tile up to that level's LEVL section: the model
// ends at that level (the first level_sizes[k] points, the coarser levels with their
// figures and chains but no mesh, that level's mesh as a full read has it), in memory
// (decode_tile) and from a file (read_tile). read_tile reads only that prefix: a byte
// flipped in it is refused, one beyond it is never read. decode_tile, which holds the
// whole file, checks every byte.
TEST(TileFile, OneLevelReadEndsAtThatLevelAndReadsOnlyItsPrefix) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "tnm_tile_level_read_test";
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = dir / "t.tnt";
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const TNModel m = random_model(seed);
    const std::string bytes = encode_tile(m);
    write_file_atomic(path, bytes);
    const std::size_t nl = m.levels.size();
    for (std::size_t k = 0; k <= nl; ++k) {
      SCOPED_TRACE("level " + std::to_string(k));
      for (const TNModel& one : {decode_tile(bytes, "random", k), read_tile(path, k)}) {
        const std::size_t take = k < nl ? k + 1 : nl;
        ASSERT_EQ(one.levels.size(), take);
        const std::vector<std::uint32_t> sizes(
            m.points.level_sizes().begin(),
            m.points.level_sizes().begin() + static_cast<std::ptrdiff_t>(take));
        EXPECT_EQ(one.points.level_sizes(), sizes);
        ASSERT_EQ(one.points.size(), take ? sizes.back() : 0u);
        if (one.points.size())
          EXPECT_EQ(std::memcmp(one.points.points().data(), m.points.points().data(),
                                one.points.size() * sizeof(Vec3)),
                    0);
        EXPECT_TRUE(std::equal(one.points.all_flags().begin(), one.points.all_flags().end(),
                               m.points.all_flags().begin()));
        EXPECT_EQ(one.crs_wkt, m.crs_wkt);
        EXPECT_EQ(one.networks, m.networks);
        EXPECT_EQ(one.bridges, m.bridges);
        EXPECT_EQ(one.report, m.report);
        for (std::size_t j = 0; j < take; ++j) {
          EXPECT_EQ(std::bit_cast<std::uint64_t>(one.levels[j].tolerance),
                    std::bit_cast<std::uint64_t>(m.levels[j].tolerance));
          EXPECT_EQ(one.levels[j].chains, m.levels[j].chains);
          if (j == k)
            EXPECT_EQ(one.levels[j].mesh, m.levels[j].mesh);
          else
            EXPECT_EQ(one.levels[j].mesh.num_half_edges(), 0u);
        }
      }
    }
    if (::testing::Test::HasFailure()) break;
  }
  // The tiny model's level 0 ends with its sixth section (HEAD NETW BRDG REPT PNTS LEVL).
  const std::string good = encode_tile(test::tiny_model());
  const auto secs = sections_of(good);
  ASSERT_EQ(secs.size(), 8u);
  const std::size_t prefix_end = secs[5].payload + secs[5].length + 4;
  int unread = 0;
  for (std::size_t at = 0; at < good.size(); at += 3) {
    std::string b = good;
    b[at] = static_cast<char>(b[at] ^ 0x01);
    EXPECT_THROW(decode_tile(b, "tiny", 0), RuntimeError) << "byte " << at;
    write_file_atomic(path, b);
    EXPECT_THROW(read_tile(path, 1), RuntimeError) << "byte " << at;
    if (at == 12) continue;  // the section count's low bit: 9 bounds the 6 read as well as 8
    if (at < prefix_end) {
      EXPECT_THROW(read_tile(path, 0), RuntimeError) << "byte " << at;
    } else {
      const TNModel one = read_tile(path, 0);
      EXPECT_EQ(one.levels.size(), 1u);
      EXPECT_EQ(one.levels[0].mesh, test::tiny_model().levels[0].mesh);
      ++unread;
    }
  }
  EXPECT_GT(unread, 10);
  // A file cut after level 0's sections still gives level 0, and is refused for level 1.
  write_file_atomic(path, good.substr(0, prefix_end));
  EXPECT_EQ(read_tile(path, 0).levels.size(), 1u);
  try {
    read_tile(path, 1);
    FAIL() << "no error";
  } catch (const RuntimeError& e) {
    EXPECT_THAT(e.what(), HasSubstr("truncated at byte " + std::to_string(prefix_end)));
  }
  std::filesystem::remove_all(dir);
}

// One level over an n x n fractal grid, two triangles per cell.
TNModel grid_tile(int n, std::uint32_t seed) {
  const auto grid = test::fractal_grid(n, n, 2.0, seed);
  TNModel m;
  for (const auto& p : grid.posts()) m.points.add(p, kPointTerrain);
  Level lv;
  for (int r = 0; r + 1 < grid.rows; ++r)
    for (int c = 0; c + 1 < grid.cols; ++c) {
      const VertexId a = r * grid.cols + c, b = a + 1, d = a + grid.cols, e = d + 1;
      lv.mesh.add_triangle(a, b, e);
      lv.mesh.add_triangle(a, e, d);
    }
  lv.mesh.build_twins();
  m.levels.push_back(lv);
  m.points.set_level_sizes({static_cast<std::uint32_t>(m.points.size())});
  return m;
}

TEST(TileFile, LargeModelRoundTrips) {
  // A 300 x 300 grid (179 402 triangles): checks speed and the bulk array paths.
  const TNModel m = grid_tile(300, 7);
  const std::string bytes = encode_tile(m);
  expect_same_model(decode_tile(bytes, "large"), m);
}

// The streamed write: the same bytes as encode_tile, with the crc32, size and content
// hash the store records computed on the way.
void expect_streamed_like_encoded(const TNModel& m, const std::filesystem::path& path) {
  TNModel taken = m;
  const WrittenFile w = write_tile(path, std::move(taken));
  EXPECT_TRUE(taken.levels.empty());  // NOLINT(bugprone-use-after-move): left empty on purpose
  const std::string bytes = read_file(path);
  EXPECT_EQ(bytes, encode_tile(m));
  EXPECT_EQ(w.bytes, bytes.size());
  EXPECT_EQ(w.crc32, crc32(bytes.data(), bytes.size()));
  Hash64 h;
  h.add(bytes);
  EXPECT_EQ(w.content_hash, h.hex());
}

TEST(TileFile, StreamedWriteGivesTheEncodedBytes) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "tnm_tile_stream_test";
  std::filesystem::create_directories(dir);
  expect_streamed_like_encoded(test::tiny_model(), dir / "tiny.tnt");
  expect_streamed_like_encoded(TNModel{}, dir / "empty.tnt");
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    expect_streamed_like_encoded(random_model(seed), dir / "random.tnt");
  }
  // Larger than the streaming chunk (1 MiB): a 400 x 400 grid, about 10 MB.
  const TNModel big = grid_tile(400, 3);
  expect_streamed_like_encoded(big, dir / "big.tnt");
  // A disk that fills keeps the previous file and leaves no temporary one.
  const std::string before = read_file(dir / "big.tnt");
  struct rlimit old_limit {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old_limit;
  small.rlim_cur = 3 << 20;  // fails a few chunks in
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  TNModel again = big;
  EXPECT_THROW(write_tile(dir / "big.tnt", std::move(again)), RuntimeError);
  ::setrlimit(RLIMIT_FSIZE, &old_limit);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_EQ(read_file(dir / "big.tnt"), before);
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  std::filesystem::remove_all(dir);
}

TEST(TileFile, EncodeRefusesAStructurallyBrokenModel) {
  TNModel m = test::tiny_model();
  m.levels[0].chains.pop_back();
  try {
    encode_tile(m);
    FAIL() << "no error";
  } catch (const RuntimeError& e) {
    EXPECT_THAT(e.what(), HasSubstr("level 0: 2 chain sets for 3 networks"));
  }
}

TEST(TileFile, WrongMagicIsRefused) {
  std::string b = encode_tile(test::tiny_model());
  b[0] = 'X';
  EXPECT_THAT(decode_error(b), HasSubstr("tiles/3_4.tnt: not a tnm tile file"));
  EXPECT_THAT(decode_error("PK\3\4 a zip file"), HasSubstr("not a tnm tile file"));
  EXPECT_THAT(decode_error("abc"), HasSubstr("not a tnm tile file"));
}

TEST(TileFile, FutureVersionIsRefused) {
  std::string b = encode_tile(test::tiny_model());
  put_u32(b, 8, kTileFormatVersion + 1);
  reseal(b);
  EXPECT_THAT(decode_error(b), HasSubstr("tiles/3_4.tnt: " + version_refused()));
}

TEST(TileFile, FlippedByteInEachSectionNamesTheSection) {
  const std::string good = encode_tile(test::tiny_model());
  for (const auto& s : sections_of(good)) {
    for (std::size_t at : {s.payload, s.payload + s.length / 2, s.payload + s.length - 1}) {
      std::string b = good;
      b[at] = static_cast<char>(b[at] ^ 0x10);
      EXPECT_THAT(decode_error(b), HasSubstr("tiles/3_4.tnt: section " + s.tag + " checksum mismatch"))
          << "byte " << at;
    }
  }
}

TEST(TileFile, EverySingleByteFlipIsRefused) {
  const std::string good = encode_tile(test::tiny_model());
  for (std::size_t at = 0; at < good.size(); ++at)
    for (unsigned char mask : {0x01, 0x80}) {
      std::string b = good;
      b[at] = static_cast<char>(b[at] ^ mask);
      ASSERT_THAT(decode_error(b), HasSubstr("tiles/3_4.tnt: ")) << "byte " << at << " mask " << int(mask);
    }
}

TEST(TileFile, EveryTruncationIsRefusedAsTruncated) {
  const std::string good = encode_tile(test::tiny_model());
  for (std::size_t len = 0; len < good.size(); ++len)
    ASSERT_THAT(decode_error(good.substr(0, len)),
                HasSubstr("tiles/3_4.tnt: truncated at byte " + std::to_string(len)))
        << "length " << len;
}

TEST(TileFile, TrailingGarbageIsRefused) {
  const std::string good = encode_tile(test::tiny_model());
  EXPECT_THAT(decode_error(good + "x"), HasSubstr("1 bytes of trailing garbage after the trailer at byte " +
                                                  std::to_string(good.size())));
  EXPECT_THAT(decode_error(good + good), HasSubstr("trailing garbage"));
}

TEST(TileFile, ImplausibleCountsAreRefusedBeforeAllocating) {
  const std::string good = encode_tile(test::tiny_model());
  const auto secs = sections_of(good);
  // The network count (first u64 of NETW), the coordinate count (first u64 of PNTS) and
  // the first level's half-edge count, each set to 2^62 with valid checksums.
  const std::size_t levl_first_mesh = secs[5].payload + 32;
  for (auto [at, tag] : {std::pair{secs[1].payload, "NETW"}, std::pair{secs[4].payload, "PNTS"},
                         std::pair{levl_first_mesh, "LEVL"}}) {
    std::string b = good;
    put_u64(b, at, 1ull << 62);
    reseal(b);
    EXPECT_THAT(decode_error(b),
                HasSubstr(std::string("section ") + tag + ": implausible count 4611686018427387904"));
  }
  // A section length beyond the end of the file.
  std::string b = good;
  put_u64(b, secs[5].header + 4, ~0ull);
  EXPECT_THAT(decode_error(b),
              HasSubstr("truncated at byte " + std::to_string(good.size()) + " (section LEVL"));
}

TEST(TileFile, OutOfRangeIndicesAreRefusedEvenWithValidChecksums) {
  const std::string good = encode_tile(test::tiny_model());
  const auto secs = sections_of(good);
  std::string b = good;
  // Level 0's packed mesh follows its 4 figures, half-edge count and byte count; its
  // first byte is the first origin's zigzag delta: 0x7E is +63, beyond the 20 points.
  b[secs[5].payload + 32 + 8 + 8] = 0x7E;
  reseal(b);
  EXPECT_THAT(decode_error(b), HasSubstr("inconsistent tile: level 0: half-edge 0 origin 63 out of range"));
  b = good;
  b[secs[1].payload + 8 + 8 + 6] = 9;  // class byte of network "rivers"
  reseal(b);
  EXPECT_THAT(decode_error(b), HasSubstr("section NETW: unknown network class 9"));
}

// The packed meshes (README.md): origins, twins once per pair, flag runs. A raster
// tile's mesh takes well under a fifth of its 54 raw bytes per cell, and a packed mesh
// that no encoder writes is refused with checksums intact.
TEST(TileFile, MeshesArePackedAndBadPackingIsRefused) {
  const TNModel grid = grid_tile(300, 7);
  const std::string big = encode_tile(grid);
  const auto gsecs = sections_of(big);
  const double cells = 299.0 * 299.0;
  EXPECT_LT(gsecs[5].length / cells, 14.0) << gsecs[5].length << " LEVL bytes";
  EXPECT_LT(big.size() / cells, 40.0) << big.size() << " bytes";

  // A long strip of triangles packs to under 2 bytes per half-edge, and reads back.
  TNModel strip;
  for (int i = 0; i < 3000; ++i) strip.points.add({i * 0.5, (i % 2) * 1.0, 0.0}, kPointTerrain);
  Level sl;
  for (VertexId i = 0; i + 2 < 3000; ++i)
    if (i % 2 == 0)
      sl.mesh.add_triangle(i, i + 1, i + 2);
    else
      sl.mesh.add_triangle(i, i + 2, i + 1);
  sl.mesh.build_twins();
  strip.levels.push_back(sl);
  strip.points.set_level_sizes({3000});
  const std::string sb = encode_tile(strip);
  EXPECT_LT(static_cast<double>(sections_of(sb)[5].length) / sl.mesh.num_half_edges(), 2.0);
  expect_same_model(decode_tile(sb, "strip"), strip);

  const TNModel tiny = test::tiny_model();
  const std::string good = encode_tile(tiny);
  const auto secs = sections_of(good);
  const std::size_t lv0 = secs[5].payload + 32;  // level 0: half-edge count, then the packed bytes
  EXPECT_EQ(get_u64(good, lv0), tiny.levels[0].mesh.num_half_edges());
  const std::size_t packed = get_u64(good, lv0 + 8), at = lv0 + 16;
  // The first origin's zigzag delta (from 0), then after every origin the twins.
  EXPECT_EQ(static_cast<std::uint8_t>(good[at]), 2 * tiny.levels[0].mesh.origin(0));
  const auto with = [&](std::size_t i, char v) {
    std::string b = good;
    b[i] = v;
    reseal(b);
    return decode_error(b);
  };
  const std::size_t twins = at + tiny.levels[0].mesh.num_half_edges();  // origins are one byte each here
  ASSERT_LT(tiny.levels[0].mesh.num_half_edges(), 64u);
  EXPECT_THAT(with(twins, 0x7F), HasSubstr("twin of half-edge 0 is not a free half-edge"));
  EXPECT_THAT(with(at + packed - 1, static_cast<char>(0x80)), HasSubstr("packed mesh: truncated"));
  EXPECT_THAT(with(at + packed - 1, 0x7F), HasSubstr("flag run beyond the half-edges"));
  // Asymmetric twins are no mesh: refused before anything is written.
  TNModel bad = tiny;
  HalfEdgeId inner = 0;
  while (tiny.levels[0].mesh.twin(inner) == kNone) ++inner;
  bad.levels[0].mesh.set_twin(inner, kNone);
  try {
    encode_tile(bad);
    FAIL() << "no error";
  } catch (const RuntimeError& e) {
    EXPECT_THAT(e.what(), HasSubstr("is not its pair"));
  }
}

TEST(TileFile, UnknownSectionsAreSkippedAndMissingOnesRefused) {
  const std::string good = encode_tile(test::tiny_model());
  const auto secs = sections_of(good);
  // Insert an optional section "XTRA" before the trailer.
  std::string extra = "XTRA" + std::string(8, '\0') + "hello" + std::string(4, '\0');
  put_u64(extra, 4, 5);
  put_u32(extra, 17, crc32("hello", 5));
  std::string b = good.substr(0, good.size() - 12) + extra + good.substr(good.size() - 12);
  put_u32(b, 12, static_cast<std::uint32_t>(secs.size() + 1));
  reseal(b);
  expect_same_model(decode_tile(b, "extra"), test::tiny_model());
  // Renaming BRDG makes it unknown, so the tile lacks its bridges.
  b = good;
  b.replace(secs[2].header, 4, "BRDX");
  reseal(b);
  EXPECT_THAT(decode_error(b), HasSubstr("missing section BRDG"));
  // The level sections come in pairs, PNTS then LEVL, one pair per level HEAD declares,
  // after the four others.
  const auto swapped = [&](std::size_t i, const char* tag) {
    std::string c = good;
    c.replace(secs[i].header, 4, tag);
    reseal(c);
    return decode_error(c);
  };
  EXPECT_THAT(swapped(5, "PNTS"), HasSubstr("section PNTS at byte " + std::to_string(secs[5].header) +
                                            " where LEVL of level 0 was expected"));
  EXPECT_THAT(swapped(4, "LEVL"), HasSubstr("where PNTS of level 0 was expected"));
  EXPECT_THAT(swapped(6, "REPT"), HasSubstr("section REPT appears twice"));
  std::string one_level = good.substr(0, secs[6].header) + good.substr(good.size() - 12);
  put_u32(one_level, 12, 6);
  reseal(one_level);
  EXPECT_THAT(decode_error(one_level), HasSubstr("section HEAD declares 2 levels, the file has 1"));
  std::string no_levl = good.substr(0, secs[7].header) + good.substr(good.size() - 12);
  put_u32(no_levl, 12, 7);
  reseal(no_levl);
  EXPECT_THAT(decode_error(no_levl), HasSubstr("missing section LEVL of level 1"));
}

}  // namespace
}  // namespace tnm
