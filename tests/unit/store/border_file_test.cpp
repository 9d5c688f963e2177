#include "store/border_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "core/error.hpp"
#include "model/point_store.hpp"
#include "store/tile_file.hpp"
#include "support/synthetic.hpp"
#include "unit/store/framing_util.hpp"
#include "unit/store/tiny_model.hpp"

namespace tnm {
namespace {

namespace fs = std::filesystem;
using test::get_u32;
using test::get_u64;
using test::put_u64;
using test::reseal;
using test::sections_of;
using ::testing::HasSubstr;

// Border V_1_0 of a 10 m tiling: x = x0 + 10 exactly, y from y0 to y0 + 10, seven
// vertices sorted along y. The two end corners are locked (min_level 0), a link
// crossing at y0 + 4.25 is locked too, the rest appear at levels 1..3.
//
//   y0+10  C  corner, locked, level 0
//          |
//          o  level 2
//          o  level 3
//          X  link crossing, locked, level 0
//          o  level 1
//          o  level 3
//   y0     C  corner, locked, level 0
BorderData sample_border() {
  BorderData b;
  b.name = "V_1_0";
  b.input_hash = "9f3a1c0d5e7b2468";
  const double x = test::kTinyX0 + 10;
  const double ys[] = {0, 1.5, 3, 4.25, 6, 8.5, 10};
  const std::uint8_t levels[] = {0, 3, 1, 0, 3, 2, 0};
  for (int i = 0; i < 7; ++i) {
    b.points.push_back({x, test::kTinyY0 + ys[i], 100 + 0.125 * i});
    std::uint8_t f = kPointTerrain | kPointBorder;
    if (i == 0 || i == 6) f |= kPointCorner | kPointLocked;
    if (i == 3) f = kPointNetwork | kPointBorder | kPointLocked;
    b.flags.push_back(f);
    b.min_level.push_back(levels[i]);
  }
  return b;
}

// NaN != NaN, so points are compared bit for bit.
void expect_same_border(const BorderData& a, const BorderData& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.input_hash, b.input_hash);
  ASSERT_EQ(a.points.size(), b.points.size());
  if (!a.points.empty()) {
    EXPECT_EQ(std::memcmp(a.points.data(), b.points.data(), a.points.size() * sizeof(Vec3)), 0);
  }
  EXPECT_EQ(a.flags, b.flags);
  EXPECT_EQ(a.min_level, b.min_level);
}

std::string error_of_runtime(const auto& fn) {
  try {
    fn();
  } catch (const RuntimeError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string decode_error(const std::string& bytes) {
  try {
    decode_border(bytes, "borders/V_1_0.tnb");
  } catch (const RuntimeError& e) {
    return e.what();
  }
  return "(no error)";
}

BorderData random_border(std::uint64_t seed) {
  test::Rng rng(seed);
  const auto pick = [&](std::size_t n) { return static_cast<std::size_t>(rng.next() % n); };
  const double specials[] = {-0.0,
                             std::numeric_limits<double>::denorm_min(),
                             1e308,
                             -std::numeric_limits<double>::infinity(),
                             std::nextafter(1.0, 0.0),
                             std::numeric_limits<double>::quiet_NaN()};
  const auto value = [&] { return pick(5) == 0 ? specials[pick(6)] : rng.uniform(-1e7, 1e7); };
  BorderData b;
  for (std::size_t i = 0, n = pick(10); i < n; ++i) b.name += static_cast<char>(rng.next() & 0xFF);
  for (std::size_t i = 0, n = pick(20); i < n; ++i) b.input_hash += static_cast<char>(rng.next() & 0xFF);
  for (std::size_t i = 0, n = pick(400); i < n; ++i) {
    b.points.push_back({value(), value(), value()});
    b.flags.push_back(static_cast<std::uint8_t>(rng.next()));
    b.min_level.push_back(static_cast<std::uint8_t>(rng.next()));
  }
  return b;
}

TEST(BorderFile, RoundTripIsLossless) {
  const BorderData b = sample_border();
  const BorderData back = decode_border(encode_border(b), "b");
  EXPECT_EQ(back, b);
  expect_same_border(back, b);
  EXPECT_EQ(decode_border(encode_border(BorderData{}), "empty"), BorderData{});
}

TEST(BorderFile, RandomBordersRoundTripBitExactly) {
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const BorderData b = random_border(seed);
    const std::string bytes = encode_border(b);
    const BorderData back = decode_border(bytes, "random");
    expect_same_border(back, b);
    EXPECT_EQ(encode_border(back), bytes);
    if (::testing::Test::HasFailure()) break;
  }
}

TEST(BorderFile, EncodingIsDeterministic) {
  const BorderData b = sample_border();
  const std::string a = encode_border(b);
  const BorderData copy = b;
  EXPECT_EQ(encode_border(copy), a);
  EXPECT_EQ(encode_border(decode_border(a, "b")), a);
  // Any change of content changes the bytes (and so the manifest's crc32).
  BorderData moved = b;
  moved.points[2].z = std::nextafter(moved.points[2].z, 1e9);
  EXPECT_NE(encode_border(moved), a);
}

TEST(BorderFile, LayoutMatchesTheReadme) {
  const BorderData b = sample_border();
  const std::string bytes = encode_border(b);
  EXPECT_EQ(bytes.substr(0, 8), std::string("TNMBORD\0", 8));
  EXPECT_EQ(get_u32(bytes, 8), kBorderFormatVersion);
  const auto secs = sections_of(bytes);
  ASSERT_EQ(secs.size(), 2u);
  EXPECT_EQ(secs[0].tag, "HEAD");
  EXPECT_EQ(secs[1].tag, "PNTS");
  // HEAD: str name, str input_hash, u64 points.
  EXPECT_EQ(secs[0].length, 8 + 5 + 8 + 16 + 8u);
  EXPECT_EQ(bytes.substr(secs[0].payload + 8, 5), "V_1_0");
  EXPECT_EQ(get_u64(bytes, secs[0].payload + 8 + 5 + 8 + 16), 7u);
  // PNTS: array<f64> (21 coordinates), array<u8> flags, array<u8> min_level.
  EXPECT_EQ(secs[1].length, 8 + 21 * 8 + 8 + 7 + 8 + 7u);
  EXPECT_EQ(get_u64(bytes, secs[1].payload), 21u);
  const std::size_t trailer = secs[1].payload + secs[1].length + 4;
  ASSERT_EQ(trailer + 12, bytes.size());
  EXPECT_EQ(bytes.substr(trailer, 8), std::string("TNMEND\0\0", 8));
  EXPECT_EQ(get_u32(bytes, trailer + 8), crc32(bytes.data(), trailer));
}

TEST(BorderFile, EncodeRefusesMismatchedLengths) {
  BorderData b = sample_border();
  b.flags.pop_back();
  EXPECT_THAT(error_of_runtime([&] { encode_border(b); }),
              HasSubstr("encode_border: border V_1_0: 6 point flags for 7 points"));
  b = sample_border();
  b.min_level.push_back(0);
  EXPECT_THAT(error_of_runtime([&] { encode_border(b); }),
              HasSubstr("encode_border: border V_1_0: 8 min_level values for 7 points"));
}

TEST(BorderFile, WrongMagicAndVersionAreRefused) {
  std::string b = encode_border(sample_border());
  b[3] = 'X';
  EXPECT_EQ(decode_error(b), "borders/V_1_0.tnb: not a tnm border file (bad magic)");
  // A tile file is not a border file.
  EXPECT_EQ(decode_error(encode_tile(test::tiny_model())),
            "borders/V_1_0.tnb: not a tnm border file (bad magic)");
  b = encode_border(sample_border());
  test::put_u32(b, 8, 7);
  reseal(b);
  EXPECT_EQ(decode_error(b), "borders/V_1_0.tnb: format version 7, this tnm reads 1");
}

TEST(BorderFile, EverySingleByteFlipIsRefused) {
  const std::string good = encode_border(sample_border());
  for (std::size_t at = 0; at < good.size(); ++at)
    for (unsigned char mask : {0x01, 0x80}) {
      std::string b = good;
      b[at] = static_cast<char>(b[at] ^ mask);
      ASSERT_THAT(decode_error(b), HasSubstr("borders/V_1_0.tnb: "))
          << "byte " << at << " mask " << int(mask);
    }
  // Inside a payload the message names the section.
  for (const auto& s : sections_of(good)) {
    std::string b = good;
    b[s.payload + s.length / 2] ^= 0x04;
    EXPECT_THAT(decode_error(b), HasSubstr("section " + s.tag + " checksum mismatch"));
  }
}

TEST(BorderFile, EveryTruncationIsRefusedAsTruncated) {
  const std::string good = encode_border(sample_border());
  for (std::size_t len = 0; len < good.size(); ++len)
    ASSERT_THAT(decode_error(good.substr(0, len)),
                HasSubstr("borders/V_1_0.tnb: truncated at byte " + std::to_string(len)))
        << "length " << len;
  EXPECT_THAT(decode_error(good + "zz"), HasSubstr("2 bytes of trailing garbage after the trailer"));
}

TEST(BorderFile, InconsistentContentIsRefusedEvenWithValidChecksums) {
  const std::string good = encode_border(sample_border());
  const auto secs = sections_of(good);
  // HEAD declares 8 points.
  std::string b = good;
  put_u64(b, secs[0].payload + 8 + 5 + 8 + 16, 8);
  reseal(b);
  EXPECT_EQ(decode_error(b), "borders/V_1_0.tnb: section HEAD declares 8 points, section PNTS holds 7");
  // The coordinate count set to 20 (not a multiple of 3; the payload then has 8 bytes left over too).
  b = good;
  put_u64(b, secs[1].payload, 20);
  reseal(b);
  EXPECT_THAT(decode_error(b), HasSubstr("section PNTS: coordinate count 20 is not a multiple of 3"));
  // A count of 2^62 is refused before anything is allocated.
  b = good;
  put_u64(b, secs[1].payload, 1ull << 62);
  reseal(b);
  EXPECT_THAT(decode_error(b), HasSubstr("section PNTS: implausible count 4611686018427387904"));
  // One flag fewer: the min_level array then starts a byte early and the counts disagree.
  b = good;
  const std::size_t flags_at = secs[1].payload + 8 + 21 * 8;
  put_u64(b, flags_at, 6);
  reseal(b);
  EXPECT_THAT(decode_error(b), HasSubstr("borders/V_1_0.tnb: section PNTS: "));
  // A required section renamed is missing.
  b = good;
  b.replace(secs[1].header, 4, "PNTZ");
  reseal(b);
  EXPECT_EQ(decode_error(b), "borders/V_1_0.tnb: missing section PNTS");
}

TEST(BorderFile, FlagAndLevelCountsMustMatchThePoints) {
  // A well-framed file whose PNTS payload holds 7 points, 6 flags and 8 min_level
  // values (built by hand: the encoder refuses such data).
  const BorderData b = sample_border();
  const std::string good = encode_border(b);
  const auto secs = sections_of(good);
  std::string payload = good.substr(secs[1].payload, 8 + 21 * 8);
  std::string arrays(8 + 6 + 8 + 8, '\0');
  put_u64(arrays, 0, 6);
  for (int i = 0; i < 6; ++i) arrays[8 + i] = static_cast<char>(b.flags[i]);
  put_u64(arrays, 14, 8);
  payload += arrays;
  std::string bytes = good.substr(0, secs[1].header) + "PNTS" + std::string(8, '\0') + payload +
                      std::string(4, '\0') + good.substr(good.size() - 12);
  put_u64(bytes, secs[1].header + 4, payload.size());
  reseal(bytes);
  EXPECT_EQ(decode_error(bytes), "borders/V_1_0.tnb: section PNTS: 6 point flags for 7 points");
}

class BorderFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tnm_border_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "borders");
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(BorderFiles, WriteReadAtomically) {
  const BorderData b = sample_border();
  const fs::path p = dir_ / "borders" / "V_1_0.tnb";
  write_border(p, b);
  EXPECT_EQ(read_border(p), b);
  EXPECT_EQ(read_file(p), encode_border(b));
  BorderData b2 = b;
  b2.min_level[1] = 2;
  write_border(p, b2);  // replaces
  EXPECT_EQ(read_border(p), b2);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir_ / "borders"))
    names.push_back(e.path().filename().string());
  EXPECT_THAT(names, ::testing::ElementsAre("V_1_0.tnb"));  // no temp file left
  EXPECT_THAT(error_of_runtime([&] { read_border(dir_ / "borders" / "H_0_0.tnb"); }),
              HasSubstr("H_0_0.tnb: cannot read (No such file or directory)"));
  // A refused write leaves the old file.
  BorderData bad = b;
  bad.flags.clear();
  EXPECT_THROW(write_border(p, bad), RuntimeError);
  EXPECT_EQ(read_border(p), b2);
}

}  // namespace
}  // namespace tnm
