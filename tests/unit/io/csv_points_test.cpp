// Plain delimited text points parsed directly (io/csv_points.hpp) give what GDAL's CSV
// driver gives, bit for bit, including files that stop being plain part way.
#include "io/csv_points.hpp"

#include <fmt/format.h>
#include <gdal_priv.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "gdal_fixtures.hpp"
#include "io/convex_hull.hpp"
#include "io/crs.hpp"
#include "io/readers.hpp"
#include "io/terrain_readers.hpp"
#include "model/predicates.hpp"
#include "support/synthetic.hpp"

namespace tnm {
namespace {

struct NoPlainCsv {
  explicit NoPlainCsv(bool on) : on_(on) {
    if (on_) ::setenv("TNM_TEST_NO_PLAIN_CSV", "1", 1);
  }
  ~NoPlainCsv() {
    if (on_) ::unsetenv("TNM_TEST_NO_PLAIN_CSV");
  }
  bool on_;
};

TerrainInput input(const std::string& path) {
  return test::terrain(path, "", [](TerrainInput& t) { t.crs = "EPSG:32613"; });
}

std::optional<io_detail::PlainCsv> layout(const std::string& path) {
  io_detail::OpenedTerrain o = io_detail::open_terrain(input(path), path);
  OGRLayer* layer = o.ds->GetLayer(0);
  const int zf = layer->GetLayerDefn()->GetFieldIndex(o.input.z_field.c_str());
  return io_detail::plain_csv(*o.ds, *layer, zf, path);
}

std::vector<std::string> numbers(test::Rng& rng, double x, double y, double z) {
  // Formats as exports write them: fixed, shortest round trip, exponent, integer.
  const auto f = [&](double v) -> std::string {
    switch (rng.next() % 4) {
      case 0:
        return fmt::format("{:.3f}", v);
      case 1:
        return fmt::format("{}", v);
      case 2:
        return fmt::format("{:.12e}", v);
      default:
        return fmt::format("{}", static_cast<long long>(v));
    }
  };
  return {f(x), f(y), f(z)};
}

// What a reading gives, or the error it throws with the file's name taken out.
struct Outcome {
  std::vector<Vec3> points;
  std::vector<Vec2> domain;
  std::uint64_t invalid = 0, duplicates = 0, unlocated = 0;
  std::vector<std::pair<Vec2, int>> skipped;
  std::string error;
  bool operator==(const Outcome&) const = default;
};

Outcome outcome(const std::string& file, const std::function<TerrainSamples()>& read) {
  Outcome o;
  try {
    const TerrainSamples s = read();
    o.points = s.points;
    o.domain = s.domain;
    o.invalid = s.invalid_skipped;
    o.duplicates = s.duplicates_skipped;
    o.unlocated = s.unlocated_skipped;
    for (const SkippedSample& k : s.skipped) o.skipped.push_back({k.at, static_cast<int>(k.fault)});
  } catch (const Error& e) {
    o.error = e.what();
    const std::string stem = std::filesystem::path(file).stem().string();
    for (const std::string& name : {file, stem})
      for (std::size_t at; (at = o.error.find(name)) != std::string::npos;)
        o.error.replace(at, name.size(), "F");
  }
  return o;
}

TEST(PlainCsv, LayoutOfHeadersSeparatorsAndHeaderlessText) {
  test::TempDir dir;
  std::ofstream(dir.file("a.csv")) << "x,y,z,label\n1.5,2.5,3,-1\n4,5,6,2\n";
  std::ofstream(dir.file("b.txt")) << "Easting;Northing;Z\r\n1;2;3\r\n4;5;6\r\n";
  std::ofstream(dir.file("c.xyz")) << "1 2 3\n4 5 6\n7 8 9";
  std::ofstream(dir.file("d.tsv")) << "id\tx\ty\tz\n1\t1\t2\t3\n";
  std::ofstream(dir.file("q.csv")) << "\"x\",\"y\",\"z\"\n1,2,3\n";  // quoted: the driver's
  const auto a = layout(dir.file("a.csv"));
  ASSERT_TRUE(a);
  EXPECT_EQ(a->sep, ',');
  EXPECT_EQ(a->fields, 4);
  EXPECT_EQ(a->x, 0);
  EXPECT_EQ(a->y, 1);
  EXPECT_EQ(a->z, 2);
  EXPECT_EQ(a->data_offset, 12u);
  const auto b = layout(dir.file("b.txt"));
  ASSERT_TRUE(b);
  EXPECT_EQ(b->sep, ';');
  EXPECT_EQ(b->data_offset, 20u);
  const auto c = layout(dir.file("c.xyz"));
  ASSERT_TRUE(c);
  EXPECT_EQ(c->sep, ' ');
  EXPECT_EQ(c->data_offset, 0u);
  EXPECT_EQ(c->z, 2);
  const auto d = layout(dir.file("d.tsv"));
  ASSERT_TRUE(d);
  EXPECT_EQ(d->sep, '\t');
  EXPECT_EQ(d->x, 1);
  EXPECT_EQ(d->z, 3);
  EXPECT_FALSE(layout(dir.file("q.csv")));

  // Parsing stops before the first line that is not plain.
  std::ofstream(dir.file("e.csv")) << "x,y,z\n1,2,3\n4,5,6\n7,8,abc\n9,9,9\n";
  const auto e = layout(dir.file("e.csv"));
  ASSERT_TRUE(e);
  std::vector<io_detail::CsvPoint> got;
  const io_detail::PlainCsvRead r = io_detail::read_plain_csv(*e, [&](auto pts, std::uint64_t fid0) {
    EXPECT_EQ(fid0, got.size() + 1);
    got.insert(got.end(), pts.begin(), pts.end());
  });
  EXPECT_EQ(r.rows, 2u);
  EXPECT_FALSE(r.complete);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[1].x, 4);
  EXPECT_EQ(got[1].z, 6);
}

// Random files, plain or with a fault at a random line (blank line, quotes, a bad or
// missing height, a sign, a field too many or too few, an overflow, spaces), read both
// ways: read_terrain (skip and fail), terrain_outline, a window read and inspect_terrain
// agree in points, outline, counts, extents, skipped samples and error messages.
TEST(PlainCsv, RandomFilesReadAsGdalsDriverReadsThem) {
  test::TempDir dir;
  const std::string utm = resolve_crs("EPSG:32613", "crs");
  int plain_files = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    SCOPED_TRACE(seed);
    test::Rng rng(seed);
    const bool header = rng.next() % 4 != 0;
    const char sep = ",; \t"[rng.next() % 4];
    const bool crlf = rng.next() % 3 == 0, last_newline = rng.next() % 4 != 0;
    const bool label = rng.next() % 2 == 0;
    const int n = 20 + static_cast<int>(rng.next() % 3000);
    const int fault_at = rng.next() % 2 ? static_cast<int>(rng.next() % n) : -1;
    const int fault = static_cast<int>(rng.next() % 9);
    std::string text;
    const std::string nl = crlf ? "\r\n" : "\n";
    const auto line = [&](std::vector<std::string> f) {
      for (std::size_t i = 0; i < f.size(); ++i) text += (i ? std::string(1, sep) : "") + f[i];
      text += nl;
    };
    if (header)
      line(label ? std::vector<std::string>{"x", "y", "z", "label"}
                 : std::vector<std::string>{"x", "y", "z"});
    for (int i = 0; i < n; ++i) {
      const double x = 500000 + rng.uniform(0, 2000),
                   y = 4500000 + (rng.next() % 2 ? i : rng.uniform(0, 2000));
      std::vector<std::string> f = numbers(rng, x, y, rng.uniform(-50, 3000));
      if (i > 0 && rng.next() % 50 == 0) f = numbers(rng, 500000, 4500000, rng.next() % 2);  // duplicate x,y
      if (label) f.push_back(std::to_string(rng.next() % 10));
      if (i == fault_at) {
        switch (fault) {
          case 0:
            text += nl;
            break;
          case 1:
            f[2] = "\"" + f[2] + "\"";
            break;
          case 2:
            f[2] = "abc";
            break;
          case 3:
            f[2] = "";
            break;
          case 4:
            f[2] = "+" + f[2];
            break;
          case 5:
            f.push_back("7");
            break;
          case 6:
            f.pop_back();
            break;
          case 7:
            f[0] = "1e400";
            break;
          default:
            if (sep != ' ') f[1] = " " + f[1];
            break;
        }
      }
      line(f);
    }
    if (!last_newline) text.resize(text.size() - nl.size());
    const std::string ext = sep == '\t' ? ".tsv" : sep == ' ' ? ".xyz" : ".csv";
    const std::string fast = dir.file(fmt::format("f{}{}", seed, ext)),
                      slow = dir.file(fmt::format("s{}{}", seed, ext));
    std::ofstream(fast, std::ios::binary) << text;
    std::ofstream(slow, std::ios::binary) << text;
    if (layout(fast)) ++plain_files;
    const Box2 box{500000 + rng.uniform(0, 1000), 4500000 + rng.uniform(0, 1000), 501500, 4502000};
    for (const char* mode : {"skip", "fail"}) {
      SCOPED_TRACE(mode);
      const Outcome a = outcome(fast, [&] { return read_terrain(input(fast), {}, utm, mode); });
      Outcome b;
      {
        const NoPlainCsv off(true);
        b = outcome(slow, [&] { return read_terrain(input(slow), {}, utm, mode); });
      }
      EXPECT_EQ(a.error, b.error);
      EXPECT_TRUE(a == b);
      const Outcome wa = outcome(fast, [&] { return read_terrain_window(input(fast), {}, utm, box, mode); });
      Outcome wb;
      {
        const NoPlainCsv off(true);
        wb = outcome(slow, [&] { return read_terrain_window(input(slow), {}, utm, box, mode); });
      }
      EXPECT_EQ(wa.error, wb.error);
      EXPECT_TRUE(wa == wb);
    }
    std::vector<Vec2> oa, ob;
    std::string ea, eb;
    try {
      oa = terrain_outline(input(fast), {}, utm);
    } catch (const Error& e) {
      ea = e.what();
    }
    {
      const NoPlainCsv off(true);
      try {
        ob = terrain_outline(input(slow), {}, utm);
      } catch (const Error& e) {
        eb = e.what();
      }
    }
    EXPECT_EQ(oa, ob);
    EXPECT_EQ(ea.empty(), eb.empty());
    // inspect_terrain: the feature count and the extent of the geometries.
    const TerrainInfo ia = inspect_terrain(input(fast), {});
    TerrainInfo ib;
    {
      const NoPlainCsv off(true);
      ib = inspect_terrain(input(slow), {});
    }
    EXPECT_EQ(ia.count, ib.count);
    EXPECT_EQ(ia.extent, ib.extent);
  }
  EXPECT_GE(plain_files, 30);  // the direct path was taken (a fault in the first lines keeps it off)
}

// The running hull of parts equals the hull of all, whatever the parts' order: random
// clouds, clouds in strips (a scan's order), lattices with collinear and repeated points.
TEST(RunningHull, EqualsTheHullOfAllParts) {
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    SCOPED_TRACE(seed);
    test::Rng rng(seed);
    std::vector<Vec3> all;
    io_detail::RunningHull running;
    const int parts = 1 + static_cast<int>(rng.next() % 12);
    for (int k = 0; k < parts; ++k) {
      std::vector<Vec2> part;
      const int n = static_cast<int>(rng.next() % 3000);
      for (int i = 0; i < n; ++i) {
        double x = rng.uniform(0, 1000),
               y = seed % 3 == 0 ? k * 100 + rng.uniform(0, 100) : rng.uniform(0, 1000);
        if (seed % 2) {
          x = std::round(x / 50) * 50;
          y = std::round(y / 50) * 50;
        }
        part.push_back({596000 + x, 243000 + y});
        all.push_back({part.back().x, part.back().y, 0});
      }
      running.add(part);
      const std::vector<Vec2>& h = running.hull();
      ASSERT_EQ(h, io_detail::convex_hull(all));
      if (h.size() < 3) continue;
      for (std::size_t i = 0; i < h.size(); ++i)  // strictly convex, counterclockwise, holding all
        ASSERT_EQ(orient2d(h[i], h[(i + 1) % h.size()], h[(i + 2) % h.size()]), 1);
      for (const Vec3& p : all)
        for (std::size_t i = 0; i < h.size(); ++i)
          ASSERT_GE(orient2d(h[i], h[(i + 1) % h.size()], p.xy()), 0);
    }
  }
}

}  // namespace
}  // namespace tnm
